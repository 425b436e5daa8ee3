#pragma once
// Output files of site_decider: checked before any work, written all or nothing.
//
//  - "-" is stdout (at most one output may use it).
//  - Paths under /dev/ and /proc/, and existing files that are not regular (FIFOs, character
//    devices, sockets), are streams: written straight through, in place, after the files.
//  - Regular files (existing or new) are written to a temporary file in the directory of
//    their real location (symlinks are followed, so the link stays and its target gets the
//    content), then renamed over it. A failure before the renames leaves every file as it
//    was: a failed run writes no regular file.
#include <string>
#include <vector>

namespace site_decider {

struct Output {
  std::string flag;  // "--json", for messages
  std::string path;  // as given
  enum Kind { kStdout, kStream, kFile } kind = kFile;
  std::string real;  // kFile: the path the content goes to (symlinks resolved)
  bool is_stdout = false;  // "-", or a stream that is this process's stdout (e.g. /dev/stdout)
  std::string text;  // the document, filled in after the plan
};

/// Classifies and checks every output: the same destination twice is a usage error
/// (returns 1), a destination that cannot be written an output error (returns 5); 0 is
/// fine. `error` gets the message, with the OS's reason.
int prepare_outputs(std::vector<Output>& outputs, std::string& error);

/// A file the run reads: the scenario, the dispersion spec, a crater catalog, a DEM.
struct Input {
  std::string what;  // "the scenario (--map)", for messages
  std::string path;
};

/// An output that is one of the inputs (the same file through any path or symlink, stdout
/// redirected to it included) is a usage error: returns 1 with `error` naming both, else 0.
/// Checked once the inputs are read and before any output is written, so that a mistyped
/// `--json mission.yaml` cannot overwrite the mission.
int check_outputs_spare_inputs(const std::vector<Output>& outputs, const std::vector<Input>& inputs, std::string& error);

/// Writes every output. Returns false with `error` set when one fails.
bool write_outputs(const std::vector<Output>& outputs, std::string& error);

}  // namespace site_decider
