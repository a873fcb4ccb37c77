#include "objrecon/segment_dnn/model_file.hpp"

#include <cmath>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <stdexcept>
#include <system_error>

namespace objrecon::segment_dnn {

namespace {

using nlohmann::json;
constexpr char kMagic[8] = {'O', 'R', 'Y', 'O', 'L', 'A', 'C', 'T'};

/// Reads little-endian integers from a byte range, throwing "truncated" past its end.
class Reader {
 public:
  Reader(const std::uint8_t* d, std::size_t n, const std::string& name) : d_(d), n_(n), name_(name) {}
  [[nodiscard]] std::size_t left() const { return n_ - pos_; }
  [[nodiscard]] std::uint64_t uint(int bytes, const char* what) {
    need(static_cast<std::size_t>(bytes), what);
    std::uint64_t v = 0;
    for (int i = 0; i < bytes; ++i) v |= static_cast<std::uint64_t>(d_[pos_ + static_cast<std::size_t>(i)]) << (8 * i);
    pos_ += static_cast<std::size_t>(bytes);
    return v;
  }
  [[nodiscard]] const std::uint8_t* take(std::uint64_t bytes, const char* what) {
    need(bytes, what);
    const std::uint8_t* p = d_ + pos_;
    pos_ += static_cast<std::size_t>(bytes);
    return p;
  }
  void need(std::uint64_t bytes, const char* what) const {
    if (bytes > left())
      throw std::runtime_error(name_ + ": truncated (" + what + " needs " + std::to_string(bytes) + " bytes, " +
                               std::to_string(left()) + " left)");
  }

 private:
  const std::uint8_t* d_;
  std::size_t n_;
  std::size_t pos_ = 0;
  const std::string& name_;
};

[[noreturn]] void bad(const std::string& name, const std::string& what) {
  throw std::runtime_error(name + ": bad metadata: " + what);
}

const json& field(const json& j, const char* key, const std::string& name) {
  const auto it = j.find(key);
  if (it == j.end()) bad(name, std::string("missing field '") + key + "'");
  return *it;
}

int get_int(const json& j, const char* key, const std::string& name, int lo, int hi) {
  const json& v = field(j, key, name);
  if (!v.is_number_integer()) bad(name, std::string("'") + key + "' must be an integer");
  const auto x = v.get<long long>();
  if (x < lo || x > hi)
    bad(name, std::string("'") + key + "' = " + std::to_string(x) + " is outside [" + std::to_string(lo) + ", " +
                  std::to_string(hi) + "]");
  return static_cast<int>(x);
}

double get_number(const json& v, const std::string& what, const std::string& name) {
  if (!v.is_number()) bad(name, "'" + what + "' must be a number");
  const double x = v.get<double>();
  if (!std::isfinite(x)) bad(name, "'" + what + "' must be finite");
  return x;
}

std::vector<double> get_numbers(const json& v, const std::string& what, const std::string& name) {
  if (!v.is_array() || v.empty()) bad(name, "'" + what + "' must be a non-empty array of numbers");
  std::vector<double> out;
  for (const auto& e : v) out.push_back(get_number(e, what, name));
  return out;
}

std::array<float, 3> get_triple(const json& j, const char* key, const std::string& name, bool positive) {
  const auto v = get_numbers(field(j, key, name), key, name);
  if (v.size() != 3) bad(name, std::string("'") + key + "' must have 3 numbers");
  for (double x : v) {
    if (positive && !(x > 0)) bad(name, std::string("'") + key + "' must be > 0");
  }
  return {static_cast<float>(v[0]), static_cast<float>(v[1]), static_cast<float>(v[2])};
}

PriorParams parse_priors(const json& p, const std::string& name) {
  if (!p.is_object()) bad(name, "'priors' must be an object");
  PriorParams out;
  const json& sizes = field(p, "conv_sizes", name);
  const json& scales = field(p, "scales", name);
  if (!sizes.is_array() || sizes.empty() || sizes.size() > 16) bad(name, "'priors.conv_sizes' must list 1..16 levels");
  if (!scales.is_array() || scales.size() != sizes.size())
    bad(name, "'priors.scales' must have one list per level of 'priors.conv_sizes'");
  for (std::size_t l = 0; l < sizes.size(); ++l) {
    const auto hw = get_numbers(sizes[l], "priors.conv_sizes", name);
    if (hw.size() != 2 || hw[0] < 1 || hw[1] < 1 || hw[0] > 4096 || hw[1] > 4096 || hw[0] != std::floor(hw[0]) ||
        hw[1] != std::floor(hw[1]))
      bad(name, "'priors.conv_sizes' entries must be [conv_h, conv_w], integers in [1, 4096]");
    PriorLevel lv;
    lv.conv_h = static_cast<int>(hw[0]);
    lv.conv_w = static_cast<int>(hw[1]);
    lv.scales = get_numbers(scales[l], "priors.scales", name);
    out.levels.push_back(std::move(lv));
  }
  out.aspect_ratios = get_numbers(field(p, "aspect_ratios", name), "priors.aspect_ratios", name);
  out.max_size = get_number(field(p, "max_size", name), "priors.max_size", name);
  try {
    out.validate();
  } catch (const std::invalid_argument& e) {
    bad(name, e.what());
  }
  return out;
}

YolactMetadata parse_metadata(const std::string& text, const std::string& name) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    throw std::runtime_error(name + ": bad metadata: not valid JSON (" + e.what() + ")");
  }
  if (!j.is_object()) bad(name, "not a JSON object");
  const json& format = field(j, "format", name);
  if (!format.is_string() || format.get<std::string>() != "objrecon-yolact") bad(name, "'format' is not \"objrecon-yolact\"");
  if (get_int(j, "version", name, 0, 1 << 30) != 1) bad(name, "metadata version is not 1");
  YolactMetadata m;
  if (const auto it = j.find("config"); it != j.end() && it->is_string()) m.config = it->get<std::string>();
  m.num_classes = get_int(j, "num_classes", name, 2, 10000);
  const json& names = field(j, "class_names", name);
  const json& ids = field(j, "class_ids", name);
  const auto n = static_cast<std::size_t>(m.num_classes - 1);
  if (!names.is_array() || names.size() != n)
    bad(name, "'class_names' has " + std::to_string(names.is_array() ? names.size() : 0) + " entries, expected num_classes - 1 = " +
                  std::to_string(n));
  if (!ids.is_array() || ids.size() != n) bad(name, "'class_ids' must have num_classes - 1 = " + std::to_string(n) + " entries");
  std::set<int> seen;
  for (std::size_t i = 0; i < n; ++i) {
    if (!names[i].is_string() || names[i].get<std::string>().empty()) bad(name, "'class_names' entries must be non-empty strings");
    m.class_names.push_back(names[i].get<std::string>());
    if (!ids[i].is_number_integer() || ids[i].get<long long>() < 1 || ids[i].get<long long>() > 65535)
      bad(name, "'class_ids' entries must be integers in [1, 65535]");
    m.class_ids.push_back(ids[i].get<int>());
    if (!seen.insert(m.class_ids.back()).second) bad(name, "'class_ids' has " + std::to_string(m.class_ids.back()) + " twice");
  }
  m.input_width = get_int(j, "input_width", name, 16, 4096);
  m.input_height = get_int(j, "input_height", name, 16, 4096);
  m.mean_bgr = get_triple(j, "mean_bgr", name, false);
  m.std_bgr = get_triple(j, "std_bgr", name, true);
  if (const auto it = j.find("channel_order"); it != j.end()) {
    if (!it->is_string() || (*it != "BGR" && *it != "RGB")) bad(name, "'channel_order' must be \"BGR\" or \"RGB\"");
    m.input_rgb = *it == "RGB";
  }
  m.priors = parse_priors(field(j, "priors", name), name);
  const json& np = field(field(j, "priors", name), "num_priors", name);
  if (!np.is_number_integer() || np.get<long long>() != static_cast<long long>(m.priors.count()))
    bad(name, "'priors.num_priors' does not match conv_sizes x scales x aspect_ratios (" + std::to_string(m.priors.count()) + ")");
  m.num_priors = m.priors.count();
  const auto var = get_numbers(field(j, "variances", name), "variances", name);
  if (var.size() != 2) bad(name, "'variances' must have 2 numbers");
  m.variances.center_variance = static_cast<float>(var[0]);
  m.variances.size_variance = static_cast<float>(var[1]);
  m.mask_dim = get_int(j, "mask_dim", name, 1, 1024);
  m.proto_height = get_int(j, "proto_height", name, 1, 4096);
  m.proto_width = get_int(j, "proto_width", name, 1, 4096);
  const json& nms = field(j, "nms", name);
  if (!nms.is_object()) bad(name, "'nms' must be an object");
  m.nms.conf_thresh = static_cast<float>(get_number(field(nms, "conf_thresh", name), "nms.conf_thresh", name));
  m.nms.nms_thresh = static_cast<float>(get_number(field(nms, "nms_thresh", name), "nms.nms_thresh", name));
  m.nms.top_k = get_int(nms, "top_k", name, 1, 100000);
  m.nms.max_num_detections = get_int(nms, "max_num_detections", name, 1, 100000);
  if (const auto it = j.find("conf_activation"); it != j.end()) {
    if (!it->is_string() || (*it != "softmax" && *it != "none")) bad(name, "'conf_activation' must be \"softmax\" or \"none\"");
    m.graph_softmax = *it == "softmax";
  }
  if (const auto it = j.find("mask_activation"); it != j.end()) {
    if (!it->is_string() || (*it != "tanh" && *it != "none")) bad(name, "'mask_activation' must be \"tanh\" or \"none\"");
    m.graph_tanh = *it == "tanh";
  }
  const json& rescore = field(j, "rescore_mask", name);
  if (!rescore.is_boolean()) bad(name, "'rescore_mask' must be true or false");
  m.rescore_mask = rescore.get<bool>();
  try {
    m.variances.validate();
    m.nms.validate();
  } catch (const std::invalid_argument& e) {
    bad(name, e.what());
  }
  return m;
}

}  // namespace

YolactModelFile parse_model_file(const std::uint8_t* data, std::size_t size, const std::string& name) {
  if (size < sizeof(kMagic) || std::memcmp(data, kMagic, sizeof(kMagic)) != 0)
    throw std::runtime_error(name + ": not an objrecon YOLACT model (bad magic)");
  Reader r(data, size, name);
  (void)r.take(sizeof(kMagic), "magic");
  const auto version = r.uint(4, "version");
  if (version != 1)
    throw std::runtime_error(name + ": model file version " + std::to_string(version) + " is not supported (expected 1)");
  const auto j = r.uint(4, "metadata length");
  if (j < 1 || j > kMaxMetadataBytes)
    throw std::runtime_error(name + ": corrupt header (metadata length " + std::to_string(j) + " outside [1, 1 MiB])");
  const std::uint8_t* meta = r.take(j, "metadata");
  const auto a = r.uint(8, "main graph length");
  if (a < 1 || a > kMaxGraphBytes)
    throw std::runtime_error(name + ": corrupt header (main graph length " + std::to_string(a) + " outside [1, 512 MiB])");
  r.need(a, "main graph");
  const std::uint8_t* main_graph = r.take(a, "main graph");
  const auto b = r.uint(8, "mask-IoU graph length");
  if (b > kMaxGraphBytes)
    throw std::runtime_error(name + ": corrupt header (mask-IoU graph length " + std::to_string(b) + " over 512 MiB)");
  const std::uint8_t* iou_graph = r.take(b, "mask-IoU graph");
  if (r.left() != 0) throw std::runtime_error(name + ": corrupt (" + std::to_string(r.left()) + " bytes after the end)");
  YolactModelFile out;
  out.meta = parse_metadata(std::string(reinterpret_cast<const char*>(meta), static_cast<std::size_t>(j)), name);
  if (out.meta.rescore_mask && b == 0) bad(name, "'rescore_mask' is true but the file has no mask-IoU graph");
  out.main_onnx.assign(main_graph, main_graph + a);
  out.maskiou_onnx.assign(iou_graph, iou_graph + b);
  return out;
}

YolactModelFile read_model_file(const std::filesystem::path& path) {
  const std::string name = path.string();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw std::runtime_error(name + ": model file does not exist");
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) throw std::runtime_error(name + ": cannot read the model file (" + ec.message() + ")");
  const std::uint64_t limit = 8 + 4 + 4 + kMaxMetadataBytes + 8 + kMaxGraphBytes + 8 + kMaxGraphBytes;
  if (size > limit) throw std::runtime_error(name + ": not an objrecon YOLACT model (too large)");
  std::ifstream f(path, std::ios::binary);
  if (!f) throw std::runtime_error(name + ": cannot open the model file");
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(size));
  if (size > 0 && !f.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(size)))
    throw std::runtime_error(name + ": cannot read the model file");
  return parse_model_file(bytes.data(), bytes.size(), name);
}

std::vector<std::uint8_t> write_model_file_bytes(const std::string& metadata_json, const std::vector<std::uint8_t>& main_onnx,
                                                 const std::vector<std::uint8_t>& maskiou_onnx) {
  std::vector<std::uint8_t> out(kMagic, kMagic + sizeof(kMagic));
  auto put = [&](std::uint64_t v, int bytes) {
    for (int i = 0; i < bytes; ++i) out.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  };
  put(1, 4);
  put(metadata_json.size(), 4);
  out.insert(out.end(), metadata_json.begin(), metadata_json.end());
  put(main_onnx.size(), 8);
  out.insert(out.end(), main_onnx.begin(), main_onnx.end());
  put(maskiou_onnx.size(), 8);
  out.insert(out.end(), maskiou_onnx.begin(), maskiou_onnx.end());
  return out;
}

}  // namespace objrecon::segment_dnn
