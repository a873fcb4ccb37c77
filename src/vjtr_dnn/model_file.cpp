#include "objrecon/vjtr_dnn/model_file.hpp"

#include <algorithm>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>

namespace objrecon::vjtr_dnn {
namespace {

constexpr char kMagic[8] = {'O', 'R', 'V', 'J', 'T', 'R', '\0', '\0'};
constexpr std::uint32_t kVersion = 1;
constexpr std::uint32_t kMaxJson = 1u << 20;
constexpr std::uint64_t kMaxOnnx = 256ull << 20;

template <typename T>
T read_le(const std::uint8_t* p) {
  T v = 0;
  for (std::size_t i = 0; i < sizeof(T); ++i) v |= static_cast<T>(static_cast<T>(p[i]) << (8 * i));
  return v;
}

template <typename T>
void put_le(std::vector<std::uint8_t>& out, T v) {
  for (std::size_t i = 0; i < sizeof(T); ++i)
    out.push_back(static_cast<std::uint8_t>((v >> (8 * i)) & 0xff));
}

VjtrModelMeta parse_meta(const std::string& text, const std::string& name) {
  auto bad = [&](const std::string& what) {
    return std::runtime_error(name + ": bad metadata: " + what);
  };
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw bad(std::string("not JSON (") + e.what() + ")");
  }
  if (!j.is_object()) throw bad("not a JSON object");
  // Checked by type first: json::value() throws a type_error (not a runtime_error, and without
  // the file name) for a "format" that is not a string (fuzz/found/fuzz_vjtr_model/).
  const auto format = j.find("format");
  if (format == j.end() || !format->is_string() || format->get<std::string>() != "objrecon-vjtr")
    throw bad("\"format\" is not \"objrecon-vjtr\"");
  VjtrModelMeta m;
  try {
    m.combo = j.at("combo").get<std::string>();
    m.channels = j.at("channels").get<std::vector<int>>();
    m.size = j.at("size").get<int>();
    m.scale_m = j.at("scale_m").get<float>();
    m.clip = j.at("clip").get<float>();
    m.stride = j.at("stride").get<int>();
    m.lattice_a = j.at("lattice_a").get<int>();
    if (j.contains("net") && j["net"].is_object()) m.depth = j["net"].value("depth", 0);
    m.params = j.value("params", std::size_t{0});
  } catch (const nlohmann::json::exception& e) {
    throw bad(e.what());
  }
  std::vector<int> sorted = m.channels;
  std::sort(sorted.begin(), sorted.end());
  if (sorted.empty() || sorted.size() > 7 || sorted.front() < 0 || sorted.back() > 6 ||
      std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end())
    throw bad("\"channels\" must be 1..7 distinct indices in 0..6");
  if (std::find(sorted.begin(), sorted.end(), 3) == sorted.end())
    throw bad("\"channels\" lacks the depth channel 3");
  if (m.size < 32 || m.size > 256 || m.size % 32 != 0)
    throw bad("\"size\" must be a multiple of 32 in [32, 256]");
  if (!(m.scale_m > 0) || !(m.clip > 0) || m.stride < 1 || m.lattice_a < 0)
    throw bad("\"scale_m\" and \"clip\" must be > 0, \"stride\" >= 1, \"lattice_a\" >= 0");
  return m;
}

}  // namespace

VjtrModelFile parse_vjtr_model(const std::uint8_t* data, std::size_t size,
                               const std::string& name) {
  if (size < 16 || std::memcmp(data, kMagic, 8) != 0)
    throw std::runtime_error(name + ": not an objrecon .vjtr model (bad magic)");
  const auto version = read_le<std::uint32_t>(data + 8);
  if (version != kVersion)
    throw std::runtime_error(name + ": unsupported .vjtr version " + std::to_string(version));
  const auto jlen = read_le<std::uint32_t>(data + 12);
  if (jlen < 1 || jlen > kMaxJson)
    throw std::runtime_error(name + ": bad metadata length " + std::to_string(jlen));
  if (size - 16 < static_cast<std::size_t>(jlen) + 8)
    throw std::runtime_error(name + ": truncated (metadata)");
  VjtrModelFile f;
  f.meta = parse_meta(std::string(reinterpret_cast<const char*>(data + 16), jlen), name);
  const std::size_t pos = 16 + static_cast<std::size_t>(jlen);
  const auto glen = read_le<std::uint64_t>(data + pos);
  if (glen < 1 || glen > kMaxOnnx)
    throw std::runtime_error(name + ": bad graph length " + std::to_string(glen));
  if (size - pos - 8 < glen) throw std::runtime_error(name + ": truncated (graph)");
  if (size - pos - 8 > glen) throw std::runtime_error(name + ": trailing bytes after the graph");
  f.onnx.assign(data + pos + 8, data + pos + 8 + glen);
  return f;
}

VjtrModelFile read_vjtr_model(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path.string() + ": cannot open the learned VJTR model");
  std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                  std::istreambuf_iterator<char>());
  if (in.bad()) throw std::runtime_error(path.string() + ": read error");
  return parse_vjtr_model(bytes.data(), bytes.size(), path.string());
}

std::vector<std::uint8_t> write_vjtr_model_bytes(const std::string& metadata_json,
                                                 const std::vector<std::uint8_t>& onnx) {
  std::vector<std::uint8_t> out(kMagic, kMagic + 8);
  put_le<std::uint32_t>(out, kVersion);
  put_le<std::uint32_t>(out, static_cast<std::uint32_t>(metadata_json.size()));
  out.insert(out.end(), metadata_json.begin(), metadata_json.end());
  put_le<std::uint64_t>(out, onnx.size());
  out.insert(out.end(), onnx.begin(), onnx.end());
  return out;
}

}  // namespace objrecon::vjtr_dnn
