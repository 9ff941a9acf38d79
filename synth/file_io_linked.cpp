// requireFileIo (synth/file_io.h) where the file functions are linked in:
// every program but btf-synth.
#include "synth/file_io.h"

namespace btf {

void requireFileIo(bool /*load*/) {}

}  // namespace btf
