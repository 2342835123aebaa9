// The thesis's tuning GUI, on the booth's side: its last capture processed again with the
// options a parameter would give, into a throw-away directory, and each view's overlay
// (the silhouette's outline, the cut line, the joints) returned as a small JPEG. Nothing is
// applied and nothing is kept.
#pragma once

#include <filesystem>

#include "appliance/pipeline/process_capture.hpp"
#include "common/wire/frame.hpp"

namespace bodybooth::daemon {

constexpr int kPreviewWidth = 960;  // px: the overlays are shrunk to at most this wide

// Throws std::invalid_argument when the capture has no views (no scan since the start).
wire::v1::Preview previewCapture(const pipeline::CaptureImages& capture,
                                 const pipeline::PipelineOptions& options,
                                 const std::filesystem::path& work_dir);

}  // namespace bodybooth::daemon
