// btf-export: a package or raw BTF as UTIA / UBO2003 image sets or Bonn's .btf.
// The command line lives in export/export_cli.cpp so tests can run it in-process.
#include "export/export_cli.h"

int main(int argc, char** argv) {
    return btf::runExport(argc, argv);
}
