#include "cmd_synth.hpp"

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
    p.scene.models_dir = options.models;
    p.sensor.kind = synth::parse_sensor(options.sensor);
    p.threads = options.threads;
    const synth::SynthSummary s = synth::generate(p, [&](std::size_t done, std::size_t total) { bar.update(done, total); });
    bar.finish();
    std::fprintf(stderr, "wrote %zu frames with %zu objects (%s sensor) to %s\n", s.frames, s.class_names.size() - 1,
                 options.sensor.c_str(), s.out_dir.string().c_str());
    return 0;
  } catch (const std::exception& e) {
    bar.finish();
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}

}  // namespace objrecon::app
