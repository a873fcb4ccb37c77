#include "objrecon/pipeline/resume.hpp"

#include <algorithm>
#include <array>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <system_error>
#include <vector>

#include "batch_json.hpp"
#include "objrecon/io/atomic_file.hpp"
#include "objrecon/io/frame_source.hpp"

namespace objrecon::pipeline {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr std::uint64_t kOffset = 1469598103934665603ull;
constexpr std::uint64_t kPrime = 1099511628211ull;

std::uint64_t fnv(std::uint64_t h, const char* p, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) {
    h ^= static_cast<unsigned char>(p[i]);
    h *= kPrime;
  }
  return h;
}

std::uint64_t fnv(std::uint64_t h, const std::string& s) { return fnv(h, s.data(), s.size()); }

std::uint64_t hash_file(std::uint64_t h, const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw io::IoError(file.string() + ": cannot open for reading (input digest)");
  std::vector<char> buf(1 << 20);
  while (in) {
    in.read(buf.data(), static_cast<std::streamsize>(buf.size()));
    h = fnv(h, buf.data(), static_cast<std::size_t>(in.gcount()));
  }
  if (in.bad()) throw io::IoError(file.string() + ": read failed (input digest)");
  return h;
}

bool is_temp_name(const std::string& n) {
  // io::write_bytes_atomic's temporary: "." + target name + ".tmp." + 6 characters.
  const std::string tag = ".tmp.";
  const auto at = n.rfind(tag);
  return n.size() > 1 && n[0] == '.' && at != std::string::npos && at > 1 &&
         n.size() == at + tag.size() + 6;
}

/// The first key (dotted path) where a and b differ, with both values.
std::string first_difference(const json& a, const json& b, const std::string& at) {
  if (a.is_object() && b.is_object()) {
    for (const auto& [k, v] : a.items()) {
      const std::string key = at.empty() ? k : at + "." + k;
      if (!b.contains(k)) return key + " is " + v.dump() + " there, missing here";
      if (std::string d = first_difference(v, b.at(k), key); !d.empty()) return d;
    }
    for (const auto& [k, v] : b.items())
      if (!a.contains(k))
        return (at.empty() ? k : at + "." + k) + " is missing there, " + v.dump() + " here";
    return "";
  }
  if (a == b) return "";
  return (at.empty() ? std::string("the manifest") : at) + " is " + a.dump() + " there, " +
         b.dump() + " here";
}

}  // namespace

std::string input_digest(const fs::path& path) {
  std::error_code ec;
  const auto st = fs::status(path, ec);
  if (!fs::exists(st)) throw io::IoError(path.string() + ": input does not exist (input digest)");
  std::uint64_t h = kOffset;
  if (!fs::is_directory(st)) return detail::hex64(hash_file(h, path));
  std::vector<fs::path> files;
  const auto opts = fs::directory_options::follow_directory_symlink;
  for (fs::recursive_directory_iterator it(path, opts, ec), end; !ec && it != end;
       it.increment(ec)) {
    std::error_code ec2;
    if (it->is_regular_file(ec2)) files.push_back(fs::relative(it->path(), path));
  }
  if (ec) throw io::IoError(path.string() + ": cannot list the input (" + ec.message() + ")");
  std::sort(files.begin(), files.end());
  for (const fs::path& rel : files) {
    const fs::path file = path / rel;
    h = fnv(h, rel.generic_string() + '\n' + std::to_string(fs::file_size(file, ec)) + '\n');
    h = hash_file(h, file);
  }
  return detail::hex64(h);
}

std::string run_manifest_json(const RunOptions& options, const std::string& source_description) {
  const std::array<const char*, 3> exports{"none", "ply", "pcd"};
  const json j{{"objrecon_run", 1},
               {"source", source_description},
               {"input_digest", options.input_digest},
               {"max_frames", options.max_frames},
               {"export", exports.at(static_cast<std::size_t>(options.export_format))},
               {"parameters", json::parse(parameters_json(options))}};
  return j.dump(2) + "\n";
}

void check_manifest(const fs::path& run_json, const std::string& on_disk,
                    const std::string& expected) {
  json there;
  try {
    there = json::parse(on_disk);
  } catch (const json::exception& e) {
    throw std::invalid_argument(run_json.string() + ": not a run manifest (" + e.what() + ")");
  }
  const std::string d = first_difference(there, json::parse(expected), "");
  if (!d.empty()) {
    throw std::invalid_argument(
        run_json.string() + ": the folder was made with other options or input (" + d +
        "); cannot resume it: run without --resume or choose another --out");
  }
}

std::size_t remove_temp_files(const fs::path& dir) {
  std::size_t n = 0;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return 0;
  std::vector<fs::path> doomed;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec))
    if (is_temp_name(it->path().filename().string())) doomed.push_back(it->path());
  for (const auto& p : doomed) n += fs::remove(p, ec) ? 1 : 0;
  return n;
}

bool folder_empty(const fs::path& dir) {
  std::error_code ec;
  if (!fs::exists(dir, ec)) return true;
  return fs::is_directory(dir, ec) && fs::directory_iterator(dir, ec) == fs::directory_iterator();
}

std::optional<FrameRecord> completed_frame(const fs::path& out_dir, const std::string& id,
                                           ExportFormat export_format) {
  std::error_code ec;
  const fs::path js = out_dir / (id + ".json");
  if (!fs::is_regular_file(js, ec) || !fs::is_regular_file(out_dir / (id + ".ply"), ec) ||
      !fs::is_regular_file(out_dir / (id + "-instances.png"), ec))
    return std::nullopt;
  try {
    const json j = json::parse(io::read_file_bytes(js));
    if (j.at("frame").get<std::string>() != id) return std::nullopt;
    FrameRecord r;
    const json& t = j.at("stage_ms");
    r.t = StageTimes{t.at("read").get<double>(), t.at("segment").get<double>(),
                     t.at("vjtr").get<double>(), t.at("bcc_drop").get<double>(),
                     t.at("write").get<double>()};
    for (const json& o : j.at("instances")) {
      const auto kept = o.at("kept").get<std::size_t>();
      r.points += kept;
      r.dropped += o.at("dropped").get<std::size_t>();
      r.objects += kept > 0 ? 1 : 0;
      if (export_format != ExportFormat::None) {
        const std::string cls = o.at("class_name").get<std::string>();
        const std::string name =
            id + "-" + std::to_string(o.at("id").get<int>()) + "-" + (cls.empty() ? "object" : cls);
        const char* ext = export_format == ExportFormat::Ply ? ".ply" : ".pcd";
        if (!fs::is_regular_file(out_dir / "objects" / (name + ext), ec)) return std::nullopt;
      }
    }
    return r;
  } catch (const std::exception&) {
    return std::nullopt;  // unreadable: redo the frame
  }
}

}  // namespace objrecon::pipeline
