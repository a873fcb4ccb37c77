#include "mat_check.hpp"

#include <zlib.h>

#include <cstdint>
#include <optional>

namespace objrecon::io::detail {
namespace {

constexpr std::uint32_t kMiInt8 = 1, kMiInt32 = 5, kMiUint32 = 6, kMiMatrix = 14,
                        kMiCompressed = 15;
constexpr std::size_t kMaxRank = 32, kMaxName = 4096;
/// Inflated bytes of a compressed variable that hold its headers: tag, flags, dims, name.
constexpr std::size_t kHeaderBytes = 8 + 16 + 8 + 8 * kMaxRank + 8 + kMaxName + 8;

struct Reader {
  std::string_view b;
  bool big = false;
  [[nodiscard]] std::optional<std::uint32_t> u32(std::size_t pos) const {
    if (pos > b.size() || b.size() - pos < 4) return std::nullopt;
    std::uint32_t v = 0;
    for (int i = 0; i < 4; ++i) {
      const auto k = pos + static_cast<std::size_t>(big ? i : 3 - i);
      v = (v << 8) | static_cast<unsigned char>(b[k]);
    }
    return v;
  }
};

/// One data element's tag at `pos`: type, payload size, payload offset, total padded size.
struct Tag {
  std::uint32_t type = 0;
  std::size_t size = 0, data = 0, total = 0;
};

std::optional<Tag> tag_at(const Reader& r, std::size_t pos) {
  const auto w0 = r.u32(pos), w1 = r.u32(pos + 4);
  if (!w0) return std::nullopt;
  Tag t;
  if ((*w0 >> 16) != 0) {  // small data element: size and type in one word, data in the next 4
    t.type = *w0 & 0xFFFFu;
    t.size = *w0 >> 16;
    if (t.size > 4) return std::nullopt;
    t.data = pos + 4;
    t.total = 8;
    return t;
  }
  if (!w1) return std::nullopt;
  t.type = *w0;
  t.size = *w1;
  t.data = pos + 8;
  t.total = 8 + (t.size + 7) / 8 * 8;
  return t;
}

/// The headers of a miMATRIX whose tag starts at 0 of `r.b`; `complete` says whether `r.b` holds
/// the whole element (else only its first bytes, from a compressed stream).
std::string check_matrix(const Reader& r, bool complete, std::vector<MatVarHeader>* headers) {
  const auto m = tag_at(r, 0);
  if (!m || m->type != kMiMatrix) return "a variable is not a MATLAB array (miMATRIX)";
  const std::size_t end = complete ? m->data + m->size : SIZE_MAX;
  if (complete && m->size > r.b.size() - m->data) return "a variable runs past its element";
  if (m->size == 0) return "";  // an empty placeholder array
  std::size_t pos = m->data;
  const auto flags = tag_at(r, pos);
  if (!flags || flags->type != kMiUint32 || flags->size != 8 || pos + flags->total > end)
    return "a variable has corrupt array flags";
  const auto cls = r.u32(flags->data);
  if (!cls) return "a variable has corrupt array flags";
  const std::uint32_t c = *cls & 0xFFu;
  if (c < 4 || c == 5 || c > 15)
    return "a variable is a cell, struct, object or sparse array (class " + std::to_string(c) +
           "); expected numeric arrays";
  pos += flags->total;
  const auto dims = tag_at(r, pos);
  if (!dims || dims->type != kMiInt32 || dims->size < 4 || dims->size > 4 * kMaxRank ||
      dims->size % 4 != 0 || pos + dims->total > end)
    return "a variable has corrupt dimensions";
  MatVarHeader h;
  bool all_dims = true;
  for (std::size_t i = 0; i < dims->size / 4; ++i) {
    const auto d = r.u32(dims->data + 4 * i);
    if (!d) {
      if (complete) return "a variable has corrupt dimensions";
      all_dims = false;
      break;
    }
    if (*d > 0x7FFFFFFFu) return "a variable has a negative dimension";
    h.dims.push_back(*d);
  }
  pos += dims->total;
  const auto name = tag_at(r, pos);
  if (!name) return complete ? "a variable has no name" : "";
  if (name->type != kMiInt8 || name->size > kMaxName || pos + name->total > end)
    return "a variable has a corrupt name";
  if (headers && all_dims && name->data <= r.b.size() && r.b.size() - name->data >= name->size) {
    h.name.assign(r.b.substr(name->data, name->size));
    headers->push_back(std::move(h));
  }
  return "";
}

/// The first kHeaderBytes inflated bytes of a compressed element (fewer when it is shorter);
/// nullopt when the stream is corrupt before them.
std::optional<std::string> inflate_head(std::string_view z) {
  std::string out(kHeaderBytes, '\0');
  z_stream s{};
  if (inflateInit(&s) != Z_OK) return std::nullopt;
  s.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(z.data()));
  s.avail_in = static_cast<uInt>(z.size());
  s.next_out = reinterpret_cast<Bytef*>(out.data());
  s.avail_out = static_cast<uInt>(out.size());
  const int rc = inflate(&s, Z_SYNC_FLUSH);
  const std::size_t n = out.size() - s.avail_out;
  inflateEnd(&s);
  if (rc != Z_OK && rc != Z_STREAM_END && !(rc == Z_BUF_ERROR && n > 0)) return std::nullopt;
  out.resize(n);
  return out;
}

}  // namespace

std::string check_mat5(std::string_view b, std::vector<MatVarHeader>* headers) {
  if (b.size() < 128) return "cannot open as a MATLAB file (shorter than the 128-byte v5 header)";
  Reader r{b, false};
  const std::string_view endian = b.substr(126, 2);
  if (endian != "IM" && endian != "MI") return "cannot open as a MATLAB file (no v5 endian mark)";
  r.big = endian == "MI";
  const auto version = static_cast<unsigned>(static_cast<unsigned char>(b[r.big ? 124 : 125]));
  const auto low = static_cast<unsigned>(static_cast<unsigned char>(b[r.big ? 125 : 124]));
  if (version != 1 || low != 0)
    return "cannot open as a MATLAB file (version " + std::to_string(version) +
           "; only v5 is read, not v7.3 / HDF5)";
  std::size_t pos = 128;
  while (pos < b.size()) {
    const auto t = tag_at(r, pos);
    if (!t) return "truncated (an element header at byte " + std::to_string(pos) + ")";
    if (t->size > b.size() - t->data)
      return "truncated (an element at byte " + std::to_string(pos) + " claims " +
             std::to_string(t->size) + " bytes, " + std::to_string(b.size() - t->data) + " left)";
    std::string err;
    if (t->type == kMiMatrix) {
      err = check_matrix(Reader{b.substr(pos, t->data - pos + t->size), r.big}, true, headers);
    } else if (t->type == kMiCompressed) {
      const auto head = inflate_head(b.substr(t->data, t->size));
      if (!head) return "a compressed variable at byte " + std::to_string(pos) + " is corrupt";
      err = check_matrix(Reader{*head, r.big}, head->size() < kHeaderBytes, headers);
    } else {
      return "unexpected element type " + std::to_string(t->type) + " at byte " +
             std::to_string(pos);
    }
    if (!err.empty()) return err + " (element at byte " + std::to_string(pos) + ")";
    // Compressed elements are not padded; uncompressed ones are, to 8 bytes (the last may not be).
    pos = t->type == kMiCompressed ? t->data + t->size : pos + t->total;
  }
  return "";
}

}  // namespace objrecon::io::detail
