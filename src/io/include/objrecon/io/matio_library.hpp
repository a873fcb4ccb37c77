// libmatio, opened (dlopen) on the first .mat file read or written, so that objrecon does not
// load it at start: libmatio brings HDF5, curl and the TLS and Kerberos libraries behind it
// (~30 shared libraries, ~10 ms of every command's start-up), for the YCB-Video meta files only.
//
// Lifetime: the library is opened once per process and never closed (dynamic_library.hpp), so
// the function pointers stay valid until exit.
#pragma once

#include <matio.h>

namespace objrecon::io {

/// The libmatio functions objrecon calls, with matio.h's own signatures.
struct MatioFunctions {
  decltype(&::Mat_Open) Open;
  decltype(&::Mat_CreateVer) CreateVer;
  decltype(&::Mat_Close) Close;
  decltype(&::Mat_VarReadInfo) VarReadInfo;
  decltype(&::Mat_VarRead) VarRead;
  decltype(&::Mat_VarCreate) VarCreate;
  decltype(&::Mat_VarWrite) VarWrite;
  decltype(&::Mat_VarFree) VarFree;
  decltype(&::Mat_SizeOfClass) SizeOfClass;
};

/// Opens libmatio on the first call (thread-safe). Throws std::runtime_error naming the Debian
/// package (libmatio11) when it cannot be loaded.
[[nodiscard]] const MatioFunctions& matio();

}  // namespace objrecon::io
