#pragma once
// Refusing work the machine cannot hold, before allocating it: an estimate of the bytes a table
// grid or a particle count needs is compared with the memory available to this process.
#include <optional>
#include <string>

namespace munsat {

// Bytes this process can still allocate: MemAvailable of /proc/meminfo, capped by a cgroup v2
// memory limit (memory.max - memory.current) when one is set. nullopt when neither can be read.
// MUNSAT_MEMORY_LIMIT_BYTES, when set, caps it further (tests of the guard).
std::optional<double> available_memory_bytes();

// Throws InputError(key, value, "needs X GB ...; Y GB are available") when bytes_needed exceeds the
// available memory (nothing is checked when it is unknown). `what` names the quantity estimated.
void check_memory(const std::string& key, const std::string& value, double bytes_needed, const std::string& what);

}  // namespace munsat
