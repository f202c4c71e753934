#pragma once
// Checkpoints: the binary file that --resume continues from, bitwise.
//
// Layout: magic "MUNSATCP", version (uint32), the scene text, then the fields of
// checkpoint_fields() in its order, then the magic again (a truncated file fails on it). Numbers are
// raw little-endian bytes; a vector is its size (uint64) then its elements; a string likewise.
//
// ONE list of fields serves both directions: checkpoint_fields(archive, runner) is a template called
// with a writer on a const Runner and with a reader on a Runner, so a field cannot be written and
// forgotten when reading (or the reverse). An archive offers
//   pod(x)   one trivially copyable value       vec(v)  a std::vector of such values
//   mat(m)   a Mat3 (9 doubles, column-major)    str(s)  a std::string
//   flag(b)  a bool (one byte)                   rng(g)  a std::mt19937_64 (its text state)
//
// Contact sub-models with per-pair history: a sub-model type that declares
//   template <class A, class P> static void checkpoint_fields(A& a, P& pairs);
// (P = Pairs or const Pairs) has it called by pair_fields(), after the list's own arrays, for each
// of the engine model's parts in their order (normal, tangential, capillary); it lists its
// history arrays with the archive calls above. Nothing else is needed for them to be saved and
// restored. The shear history of the linear law (Pairs::fs, Pairs::nprev) is part of the list's
// own arrays.
#include <string>

namespace munsat::runtime {

class Runner;

// Magic and version at the start of every checkpoint.
inline constexpr char kCheckpointMagic[8] = {'M', 'U', 'N', 'S', 'A', 'T', 'C', 'P'};
inline constexpr unsigned kCheckpointVersion = 1;

// Writes r's state to path (via path + ".tmp", renamed when complete). Errors name output.checkpoint.
void write_checkpoint(const Runner& r, const std::string& path);
// The scene text stored in a checkpoint (to build the Runner that read_checkpoint fills).
std::string checkpoint_scene_text(const std::string& path);
// Restores r's state from path (r built from the same scene). FileFormatError on a bad file.
void read_checkpoint(Runner& r, const std::string& path);

}  // namespace munsat::runtime
