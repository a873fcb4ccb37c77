// Internal: a structural check of a MATLAB v5 file before libmatio parses it. Not installed.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace objrecon::io::detail {

/// Checks what libmatio would otherwise trust when it reads variable headers: a v5 header
/// (version 0x0100, "IM" / "MI"; v4 and v7.3/HDF5 files are refused), top-level elements inside
/// the file, and for each variable (uncompressed, or the first bytes of a compressed one) a
/// miMATRIX of array flags, 1..32 dimensions and a name of at most 4096 bytes, all within its
/// element, and a class that is numeric, char or logical (no cell, struct, object or sparse
/// arrays, whose headers make libmatio allocate per element). Returns "" when the file passes,
/// else what is wrong.
/// A variable's name and dimensions, as its header gives them.
struct MatVarHeader {
  std::string name;
  std::vector<std::uint32_t> dims;
};

/// `headers`, when given, receives every variable whose name and dimensions the check read
/// (in file order), so that a caller can check sizes without opening libmatio.
[[nodiscard]] std::string check_mat5(std::string_view bytes, std::vector<MatVarHeader>* headers = nullptr);

}  // namespace objrecon::io::detail
