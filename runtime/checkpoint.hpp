#pragma once
// Checkpoints: the binary file that --resume continues from, bitwise.
//
// Layout: magic "MUNSATCP", version (uint32), the header (CheckpointHeader: scene text, base
// directory, table digest, stage position), then the fields of checkpoint_fields() in its order,
// then the magic again and zlib's crc32 of everything before it (uint32). Numbers are raw
// little-endian bytes; a vector is its size (uint64) then its elements; a string likewise.
// Written whole to FILE.tmp (checked writes, fsync) and renamed: a checkpoint on disk is complete.
// Reading checks the checksum first (any corrupted byte is refused), then every length against
// what is left of the file, then the state (verify_state: lengths consistent, indices in range,
// values finite, radii and masses > 0): a bad file is a FileFormatError naming what is wrong.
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
// (P = Pairs or const Pairs) has it called after the list's own arrays, for each of the scene's
// selected laws in their order (normal, tangential, rolling; runtime/contact/laws.hpp); it lists
// its history arrays with the archive calls above (the "epsd" rolling law: Pairs::rolling).
// Nothing else is needed for them to be saved and restored. The tangential history (Pairs::fs)
// and the previous normal (Pairs::nprev), used by every tangential law, are the list's own arrays.
#include <cstdint>
#include <string>

namespace munsat::runtime {

class Runner;

// Magic and version at the start of every checkpoint.
inline constexpr char kCheckpointMagic[8] = {'M', 'U', 'N', 'S', 'A', 'T', 'C', 'P'};
inline constexpr unsigned kCheckpointVersion = 2;

struct CheckpointHeader {
  std::string scene_text;    // the scene after its --set overrides
  std::string base_dir;      // directory relative output and table paths refer to: stored relative to
                             // the checkpoint's directory, returned absolute by read_checkpoint_header
  std::string table_digest;  // the capillary table's content digest (wet scenes; "" dry)
  std::int32_t stage_index = 0;
  bool stage_started = false, finished_all = false;
};

// Writes r's state to path (via path + ".tmp", renamed when complete). IoError when a write fails.
void write_checkpoint(const Runner& r, const std::string& path);
// The header of a checkpoint (to build the Runner that read_checkpoint fills). FileFormatError on a
// bad file (checksum included).
CheckpointHeader read_checkpoint_header(const std::string& path);
// Restores r's state from path (r built from the same scene). FileFormatError on a bad file.
void read_checkpoint(Runner& r, const std::string& path);

}  // namespace munsat::runtime
