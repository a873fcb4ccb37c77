// The custom OpenCV DNN layers objrecon's ONNX graphs use.
#pragma once

namespace objrecon::segment_dnn {

/// Registers the layer type "objrecon.DeformConv2d" (the ONNX node `DeformConv2d` of domain
/// `objrecon`, docs/yolact.md) with cv::dnn::LayerFactory. OpenCV 4.6's ONNX importer names an
/// unknown node of a non-default domain "<domain>.<op>" and hands its constant inputs (weight,
/// bias) to the layer as blobs and the computed ones (x, offset_mask) as inputs.
/// The factory is process-wide: registration happens once per process (std::call_once), before
/// the first net is read; calling again is a no-op. Thread-safe.
void register_dnn_layers();

}  // namespace objrecon::segment_dnn
