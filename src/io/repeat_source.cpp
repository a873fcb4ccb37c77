#include "objrecon/io/repeat_source.hpp"

#include <stdexcept>
#include <string>

namespace objrecon::io {
namespace {

class RepeatSource final : public FrameSource {
 public:
  RepeatSource(std::unique_ptr<FrameSource> rec, std::size_t times, std::size_t n)
      : rec_(std::move(rec)), times_(times), n_(n) {}
  [[nodiscard]] std::optional<std::size_t> size() const override { return n_ * times_; }
  [[nodiscard]] std::optional<Frame> next() override {
    if (pos_ >= n_ * times_) return std::nullopt;
    if (pos_ % n_ == 0) rec_->seek(0);
    const std::size_t at = pos_++;
    std::optional<Frame> f = rec_->next();
    if (!f)
      throw IoError(rec_->description() + ": ended after fewer frames than its size() (repeat)");
    f->index = at;
    return f;
  }
  [[nodiscard]] bool next_into(Frame& frame) override {
    if (pos_ >= n_ * times_) return false;
    if (pos_ % n_ == 0) rec_->seek(0);
    const std::size_t at = pos_++;
    if (!rec_->next_into(frame))
      throw IoError(rec_->description() + ": ended after fewer frames than its size() (repeat)");
    frame.index = at;
    return true;
  }
  void seek(std::size_t index) override {
    if (index > n_ * times_)
      throw std::out_of_range("seek(" + std::to_string(index) + ") beyond the " +
                              std::to_string(n_ * times_) + " frames");
    pos_ = index;
    if (index < n_ * times_) rec_->seek(index % n_);
  }
  [[nodiscard]] std::string description() const override {
    return rec_->description() + ", played " + std::to_string(times_) + " times";
  }
  [[nodiscard]] std::vector<std::string> class_names() const override {
    return rec_->class_names();
  }
  [[nodiscard]] std::optional<std::filesystem::path> models_dir() const override {
    return rec_->models_dir();
  }

 private:
  std::unique_ptr<FrameSource> rec_;
  std::size_t times_, n_, pos_ = 0;
};

}  // namespace

std::unique_ptr<FrameSource> repeat_source(std::unique_ptr<FrameSource> recording,
                                           std::size_t times) {
  if (!recording) throw std::invalid_argument("repeat: no recording");
  if (times == 0) throw std::invalid_argument("repeat: times must be >= 1");
  const auto n = recording->size();
  if (!n)
    throw std::invalid_argument("repeat: " + recording->description() +
                                " is live; only a recording repeats");
  if (*n == 0)
    throw std::invalid_argument("repeat: " + recording->description() + " has no frames");
  return std::make_unique<RepeatSource>(std::move(recording), times, *n);
}

}  // namespace objrecon::io
