// Internal: the JSON form of a SegmentationReport, for EvalReport::to_json.
#pragma once

#include <nlohmann/json.hpp>

#include "objrecon/eval/segmentation.hpp"

namespace objrecon::eval {

/// Totals, rates, both APs with their classes, and the frames with their matches (NaN -> null).
[[nodiscard]] nlohmann::json segmentation_json(const SegmentationReport& report);

}  // namespace objrecon::eval
