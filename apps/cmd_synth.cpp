#include "cmd_synth.hpp"

#include <algorithm>
#include <cstdio>
#include <exception>

#include "objrecon/synth/generate.hpp"
#include "progress.hpp"

namespace objrecon::app {

int run_synth_command(const SynthCliOptions& options) {
  ProgressBar bar("frames written");
  try {
    synth::SynthParams p;
    p.out_dir = options.out;
    p.scene.objects = options.objects;
    p.scene.frames = options.frames;
    p.scene.seed = options.seed;
    p.scene.motion = synth::parse_motion(options.motion);
    p.scene.slide_m = options.slide;
    p.scene.slide_start = options.slide_start;
    p.scene.models_dir = options.models;
    p.sensor.kind = synth::parse_sensor(options.sensor);
    p.threads = options.threads;
    p.layout = synth::parse_layout(options.layout);
    if (p.layout == synth::Layout::Tabletop) {
      p.scene.textured_models_dir = options.models_textured;
    } else if (p.layout == synth::Layout::YcbTrain) {
      p.train.models_dir = options.models_textured;
      p.train.frames = options.frames;
      p.train.seed = options.seed;
      p.train.objects_min = options.objects_min;
      p.train.objects_max = options.objects_max;
      p.train.distractors_min = options.distractors_min;
      p.train.distractors_max = options.distractors_max;
      p.train.frames_per_layout = options.frames_per_layout;
    } else if (p.layout == synth::Layout::Office) {
      p.office.models_dir = options.models_textured;
      p.office.frames = options.frames;
      p.office.seed = options.seed;
    }
    const synth::SynthSummary s = synth::generate(p, [&](std::size_t done, std::size_t total) { bar.update(done, total); });
    bar.finish();
    const auto named = static_cast<std::size_t>(
        std::count_if(s.class_names.begin(), s.class_names.end(), [](const std::string& n) { return !n.empty(); }));
    std::fprintf(stderr, "wrote %zu frames with %zu %s (%s sensor) to %s\n", s.frames, named,
                 p.layout == synth::Layout::Tabletop ? "objects" : "classes", options.sensor.c_str(),
                 s.out_dir.string().c_str());
    return 0;
  } catch (const std::exception& e) {
    bar.finish();
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}

}  // namespace objrecon::app
