// Internal: a structural check of a MATLAB v5 file before libmatio parses it. Not installed.
#pragma once

#include <string>
#include <string_view>

namespace objrecon::io::detail {

/// Checks what libmatio would otherwise trust when it reads variable headers: a v5 header
/// (version 0x0100, "IM" / "MI"; v4 and v7.3/HDF5 files are refused), top-level elements inside
/// the file, and for each variable (uncompressed, or the first bytes of a compressed one) a
/// miMATRIX of array flags, 1..32 dimensions and a name of at most 4096 bytes, all within its
/// element, and a class that is numeric, char or logical (no cell, struct, object or sparse
/// arrays, whose headers make libmatio allocate per element). Returns "" when the file passes,
/// else what is wrong.
[[nodiscard]] std::string check_mat5(std::string_view bytes);

}  // namespace objrecon::io::detail
