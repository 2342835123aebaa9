#include "appliance/daemon/tuning.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "common/scan/manifest.hpp"

namespace bodybooth::daemon {
namespace fs = std::filesystem;

wire::v1::Preview previewCapture(const pipeline::CaptureImages& capture,
                                 const pipeline::PipelineOptions& options,
                                 const fs::path& work_dir) {
  if (capture.views.empty())
    throw std::invalid_argument(
        "no capture to preview on yet: the booth keeps its latest scan's images for tuning "
        "(in memory, until the next scan); take a scan first");
  fs::remove_all(work_dir);
  struct Cleanup {
    const fs::path& dir;
    ~Cleanup() {
      std::error_code ignored;
      fs::remove_all(dir, ignored);
    }
  } cleanup{work_dir};
  const scan::Manifest m = pipeline::processCapture(capture, work_dir, options);
  wire::v1::Preview preview;
  preview.set_manifest_json(scan::toJson(m));
  for (const auto& [id, view] : m.views) {
    wire::v1::PreviewView* v = preview.add_views();
    v->set_view(std::string(scan::viewName(id)));
    if (view.error)
      v->set_error(view.error->step + ": " + view.error->reason);
    if (view.overlay.empty())
      continue;
    cv::Mat overlay = cv::imread((work_dir / view.overlay).string(), cv::IMREAD_COLOR);
    if (overlay.empty())
      continue;
    if (overlay.cols > kPreviewWidth)
      cv::resize(overlay, overlay, {}, static_cast<double>(kPreviewWidth) / overlay.cols,
                 static_cast<double>(kPreviewWidth) / overlay.cols, cv::INTER_AREA);
    std::vector<uchar> jpeg;
    cv::imencode(".jpg", overlay, jpeg, {cv::IMWRITE_JPEG_QUALITY, 85});
    v->set_overlay_jpeg(jpeg.data(), jpeg.size());
  }
  return preview;
}

}  // namespace bodybooth::daemon
