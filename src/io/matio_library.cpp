#include "objrecon/io/matio_library.hpp"

#include "objrecon/io/dynamic_library.hpp"

namespace objrecon::io {

const MatioFunctions& matio() {
  static const MatioFunctions f = [] {
    const auto lib = DynamicLibrary::open({"libmatio.so.11", "libmatio.so"},
                                          "libmatio for YCB-Video .mat files (Debian package libmatio11)");
    MatioFunctions m{};
    m.Open = lib.function<decltype(m.Open)>("Mat_Open");
    m.CreateVer = lib.function<decltype(m.CreateVer)>("Mat_CreateVer");
    m.Close = lib.function<decltype(m.Close)>("Mat_Close");
    m.VarReadInfo = lib.function<decltype(m.VarReadInfo)>("Mat_VarReadInfo");
    m.VarRead = lib.function<decltype(m.VarRead)>("Mat_VarRead");
    m.VarCreate = lib.function<decltype(m.VarCreate)>("Mat_VarCreate");
    m.VarWrite = lib.function<decltype(m.VarWrite)>("Mat_VarWrite");
    m.VarFree = lib.function<decltype(m.VarFree)>("Mat_VarFree");
    m.SizeOfClass = lib.function<decltype(m.SizeOfClass)>("Mat_SizeOfClass");
    return m;
  }();
  return f;
}

}  // namespace objrecon::io
