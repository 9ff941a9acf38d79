// The entry of libbtf_file_io.so (synth/file_io.h): the table of the file functions that the
// module's other files define. Built into the module only.
#include "synth/file_io.h"
#include "synth/import.h"

namespace {

btf::FileIoModule makeTable() {
    btf::FileIoModule table;
    table.abi = btf::kFileIoAbi;
    table.read_image = &btf::readImage;
    table.write_image = &btf::writeImage;
    table.read_package = &btf::readPackage;
    table.write_raw_btf = &btf::writeRawBtf;
    table.read_raw_btf = &btf::readRawBtf;
    table.write_raw_part = &btf::writeRawPart;
    table.read_raw_part_header = &btf::readRawPartHeader;
    table.read_raw_part = &btf::readRawPart;
    table.import_image_set = &btf::importImageSet;
    return table;
}

}  // namespace

// The module links with -Bsymbolic-functions, so these addresses are the module's own
// functions, never btf-synth's forwarding definitions of the same names.
extern "C" __attribute__((visibility("default"))) const btf::FileIoModule* btf_file_io_module() {
    static const btf::FileIoModule table = makeTable();
    return &table;
}
