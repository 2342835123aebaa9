#include "appliance/camera/libcamera_cameras.hpp"

#include <libcamera/camera_manager.h>
#include <libcamera/control_ids.h>
#include <libcamera/formats.h>
#include <libcamera/framebuffer_allocator.h>
#include <libcamera/libcamera.h>
#include <sys/mman.h>

#include <algorithm>
#include <array>
#include <condition_variable>
#include <map>
#include <mutex>
#include <opencv2/imgproc.hpp>
#include <optional>

#include "common/log/log.hpp"

namespace bodybooth::camera {
namespace lc = libcamera;
namespace {

int64_t monotonicNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

// The formats the booth reads, in order of preference, and how to make 8-bit BGR of each.
// libcamera names formats as DRM does: RGB888 is B, G, R in memory (OpenCV's BGR).
struct Format {
  lc::PixelFormat format;
  int channels;
  int to_bgr;  // cv::COLOR_… code, or -1 when the bytes are BGR already
};
const std::array<Format, 3> kFormats = {{{lc::formats::RGB888, 3, -1},
                                         {lc::formats::BGR888, 3, cv::COLOR_RGB2BGR},
                                         {lc::formats::XRGB8888, 4, cv::COLOR_BGRA2BGR}}};

}  // namespace

struct LibcameraCameras::Impl {
  struct Cam {
    std::string role;
    std::shared_ptr<lc::Camera> cam;
    std::unique_ptr<lc::CameraConfiguration> cfg;
    lc::Stream* stream = nullptr;
    std::unique_ptr<lc::FrameBufferAllocator> alloc;
    std::vector<std::unique_ptr<lc::Request>> requests;
    std::map<const lc::FrameBuffer*, std::pair<void*, size_t>> maps;
    Format format{};
    int width = 0, height = 0, stride = 0;
    bool started = false;
    std::vector<std::string> lockable;  // the controls this camera offers to lock
    // Shared with libcamera's thread, under Impl::mutex:
    bool wanted = false;
    int64_t after_ns = 0;
    std::optional<booth::Frame> frame;
    std::string error;  // set when the camera went away
    int64_t last_completed_ns = 0;
    int64_t armed_ns = 0;  // when a frame was last wanted of it
    std::optional<int32_t> exposure_us;
    std::optional<float> gain;
    std::optional<std::array<float, 2>> colour_gains;
    std::optional<lc::ControlList> next_controls;  // for the requests queued from now on
  };

  std::unique_ptr<lc::CameraManager> manager;
  std::array<Cam, 2> cams;
  std::mutex mutex;
  std::condition_variable changed;

  void open(Cam& c, const std::shared_ptr<lc::Camera>& cam, const LibcameraConfig& config);
  void completed(lc::Request* request);
  void close(Cam& c);
};

void LibcameraCameras::Impl::open(Cam& c, const std::shared_ptr<lc::Camera>& cam,
                                  const LibcameraConfig& config) {
  const std::string name = c.role + " camera " + cam->id();
  c.cam = cam;
  if (cam->acquire() != 0)
    throw CameraError(name + ": cannot acquire it (another program has it?)");
  c.cfg = cam->generateConfiguration({lc::StreamRole::StillCapture});
  if (!c.cfg || c.cfg->empty())
    throw CameraError(name + ": offers no still-capture stream");
  lc::StreamConfiguration& sc = c.cfg->at(0);
  const auto offered = sc.formats().pixelformats();
  const auto chosen = std::find_if(kFormats.begin(), kFormats.end(), [&](const Format& f) {
    return std::find(offered.begin(), offered.end(), f.format) != offered.end();
  });
  if (chosen == kFormats.end()) {
    std::string list;
    for (const auto& f : offered)
      list += (list.empty() ? "" : ", ") + f.toString();
    throw CameraError(name + ": offers none of RGB888, BGR888, XRGB8888 (it offers " + list + ")");
  }
  sc.pixelFormat = chosen->format;
  sc.size = {static_cast<unsigned>(config.width), static_cast<unsigned>(config.height)};
  sc.bufferCount = static_cast<unsigned>(std::max(2, config.buffers));
  const std::string requested = std::to_string(config.width) + "x" + std::to_string(config.height) +
                                "-" + chosen->format.toString();
  const auto status = c.cfg->validate();
  if (status == lc::CameraConfiguration::Invalid)
    throw CameraError(name + ": refuses " + requested);
  // The cameras' calibration holds for one image size: a camera that would deliver another
  // size (or format) is refused, naming what it offers instead; more buffers are fine.
  if (sc.pixelFormat != chosen->format || sc.size != lc::Size(static_cast<unsigned>(config.width),
                                                              static_cast<unsigned>(config.height)))
    throw CameraError(name + ": refuses " + requested + " (it would deliver " + sc.size.toString() +
                      "-" + sc.pixelFormat.toString() +
                      "; set cameras.width and cameras.height to a size it gives)");
  if (status == lc::CameraConfiguration::Adjusted) {
    BB_LOG(camera, Info) << name << ": configuration adjusted to " << sc.toString();
  }
  if (cam->configure(c.cfg.get()) != 0)
    throw CameraError(name + ": cannot be configured as " + sc.toString());
  c.format = *chosen;
  c.width = static_cast<int>(sc.size.width);
  c.height = static_cast<int>(sc.size.height);
  c.stride = static_cast<int>(sc.stride);
  c.stream = sc.stream();
  c.alloc = std::make_unique<lc::FrameBufferAllocator>(cam);
  if (c.alloc->allocate(c.stream) < 2)
    throw CameraError(name + ": cannot allocate two frame buffers");
  for (const auto& buffer : c.alloc->buffers(c.stream)) {
    const auto& plane = buffer->planes().front();
    size_t length = 0;
    for (const auto& p : buffer->planes())
      length = std::max<size_t>(length, p.offset + p.length);
    void* mem = ::mmap(nullptr, length, PROT_READ, MAP_SHARED, plane.fd.get(), 0);
    if (mem == MAP_FAILED)
      throw CameraError(name + ": cannot map a frame buffer");
    c.maps[buffer.get()] = {mem, length};
    std::unique_ptr<lc::Request> request = cam->createRequest(reinterpret_cast<uint64_t>(&c));
    if (!request || request->addBuffer(c.stream, buffer.get()) != 0)
      throw CameraError(name + ": cannot create a capture request");
    c.requests.push_back(std::move(request));
  }
  const lc::ControlInfoMap& info = cam->controls();
  const std::array<const lc::ControlId*, 5> lockable = {
      &lc::controls::AeEnable, &lc::controls::ExposureTime, &lc::controls::AnalogueGain,
      &lc::controls::AwbEnable, &lc::controls::ColourGains};
  for (const lc::ControlId* id : lockable) {
    if (info.count(id))
      c.lockable.push_back(id->name());
  }
  // The plate and the scan must share one exposure, or the whole booth reads as changed.
  if (config.lock_exposure && !info.count(&lc::controls::ExposureTime)) {
    std::string list;
    for (const auto& [id, range] : info)
      list += (list.empty() ? "" : ", ") + id->name();
    throw CameraError(name +
                      ": refuses to lock its exposure: it has no ExposureTime control (it "
                      "offers " +
                      (list.empty() ? std::string("no controls") : list) +
                      "); cameras.lock_exposure: false lets it run on its own exposure");
  }
  cam->requestCompleted.connect(this, &Impl::completed);
  cam->disconnected.connect(this, [this, &c] {
    std::lock_guard lock(mutex);
    c.error = c.role + " camera " + c.cam->id() + ": disconnected";
    changed.notify_all();
  });
  if (cam->start() != 0)
    throw CameraError(name + ": cannot start streaming");
  c.started = true;
  c.last_completed_ns = monotonicNs();
  for (auto& r : c.requests) {
    if (cam->queueRequest(r.get()) != 0)
      throw CameraError(name + ": cannot queue a request");
  }
}

void LibcameraCameras::Impl::completed(lc::Request* request) {
  if (request->status() == lc::Request::RequestCancelled)
    return;  // the camera is stopping
  Cam& c = *reinterpret_cast<Cam*>(request->cookie());
  const lc::ControlList& meta = request->metadata();
  const auto& [stream, buffer] = *request->buffers().begin();
  const int64_t ts = meta.get(lc::controls::SensorTimestamp)
                         .value_or(static_cast<int64_t>(buffer->metadata().timestamp));
  {
    std::lock_guard lock(mutex);
    c.last_completed_ns = monotonicNs();
    if (auto v = meta.get(lc::controls::ExposureTime))
      c.exposure_us = *v;
    if (auto v = meta.get(lc::controls::AnalogueGain))
      c.gain = *v;
    if (auto v = meta.get(lc::controls::ColourGains))
      c.colour_gains = std::array<float, 2>{(*v)[0], (*v)[1]};
    if (c.wanted && !c.frame && ts > c.after_ns &&
        buffer->metadata().status == lc::FrameMetadata::FrameSuccess) {
      const auto& [mem, length] = c.maps.at(buffer);
      const cv::Mat raw(c.height, c.width, CV_8UC(c.format.channels),
                        static_cast<uint8_t*>(mem) + buffer->planes().front().offset,
                        static_cast<size_t>(c.stride));
      cv::Mat bgr;
      if (c.format.to_bgr < 0)
        bgr = raw.clone();
      else
        cv::cvtColor(raw, bgr, c.format.to_bgr);
      c.frame = booth::Frame{bgr, ts};
      changed.notify_all();
    }
  }
  request->reuse(lc::Request::ReuseBuffers);
  {
    std::lock_guard lock(mutex);
    if (c.next_controls)
      request->controls().merge(*c.next_controls);
  }
  c.cam->queueRequest(request);
}

void LibcameraCameras::Impl::close(Cam& c) {
  if (!c.cam)
    return;
  if (c.started)
    c.cam->stop();
  c.cam->requestCompleted.disconnect(this);
  c.requests.clear();
  for (const auto& [buffer, map] : c.maps)
    ::munmap(map.first, map.second);
  c.maps.clear();
  if (c.alloc && c.stream)
    c.alloc->free(c.stream);
  c.alloc.reset();
  c.cam->release();
  c.cam.reset();
}

LibcameraCameras::LibcameraCameras(const LibcameraConfig& config)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.cams[0].role = "front";
  m.cams[1].role = "side";
  m.manager = std::make_unique<lc::CameraManager>();
  if (m.manager->start() != 0)
    throw CameraError("libcamera: the camera manager does not start");
  auto all = m.manager->cameras();
  std::sort(all.begin(), all.end(), [](const auto& a, const auto& b) { return a->id() < b->id(); });
  std::string seen;
  for (const auto& cam : all)
    seen += (seen.empty() ? "" : ", ") + cam->id();
  auto pick = [&](const std::string& id, size_t index, const char* role) {
    if (!id.empty()) {
      std::shared_ptr<lc::Camera> cam = m.manager->get(id);
      if (!cam)
        throw CameraError(std::string(role) + " camera \"" + id +
                          "\" is not connected (cameras: " + (seen.empty() ? "none" : seen) + ")");
      return cam;
    }
    if (index >= all.size())
      throw CameraError(std::string("libcamera sees ") + std::to_string(all.size()) +
                        " camera(s), the booth needs two (" + (seen.empty() ? "none" : seen) + ")");
    return all[index];
  };
  try {
    const auto front = pick(config.front_id, 0, "front");
    const auto side = pick(config.side_id, 1, "side");
    if (front == side)
      throw CameraError("the front and side cameras are the same camera " + front->id());
    m.open(m.cams[0], front, config);
    m.open(m.cams[1], side, config);
  } catch (...) {
    m.close(m.cams[1]);
    m.close(m.cams[0]);
    m.manager->stop();
    throw;
  }
}

LibcameraCameras::~LibcameraCameras() {
  impl_->close(impl_->cams[1]);
  impl_->close(impl_->cams[0]);
  impl_->manager->stop();
}

// Locked: auto exposure and white balance off, at the values of the last frame. Unlocked:
// both back on. Only the controls the camera offers; applied to the requests queued next.
void LibcameraCameras::setControls(bool locked) {
  Impl& m = *impl_;
  std::lock_guard lock(m.mutex);
  for (auto& c : m.cams) {
    const lc::ControlInfoMap& info = c.cam->controls();
    lc::ControlList list(lc::controls::controls);
    if (info.count(&lc::controls::AeEnable))
      list.set(lc::controls::AeEnable, !locked);
    if (info.count(&lc::controls::AwbEnable))
      list.set(lc::controls::AwbEnable, !locked);
    if (locked && info.count(&lc::controls::ExposureTime) && c.exposure_us)
      list.set(lc::controls::ExposureTime, *c.exposure_us);
    if (locked && info.count(&lc::controls::AnalogueGain) && c.gain)
      list.set(lc::controls::AnalogueGain, *c.gain);
    if (locked && info.count(&lc::controls::ColourGains) && c.colour_gains)
      list.set(lc::controls::ColourGains, lc::Span<const float, 2>(*c.colour_gains));
    c.next_controls = std::move(list);
  }
}

void LibcameraCameras::arm(bool front, bool side) {
  Impl& m = *impl_;
  std::lock_guard lock(m.mutex);
  const int64_t now = monotonicNs();
  for (auto& c : m.cams) {
    c.wanted = &c == &m.cams[0] ? front : side;
    c.after_ns = now;
    if (c.wanted)
      c.armed_ns = now;
    c.frame.reset();
  }
}

booth::Cameras::Pair LibcameraCameras::collect(booth::Millis timeout) {
  Impl& m = *impl_;
  std::unique_lock lock(m.mutex);
  auto done = [&] {
    for (const auto& c : m.cams) {
      if (!c.error.empty() || (c.wanted && !c.frame))
        return !c.error.empty();
    }
    return true;
  };
  m.changed.wait_for(lock, timeout, done);
  Pair out;
  for (auto& c : m.cams) {
    if (!c.wanted)
      continue;
    if (!c.error.empty())
      out.error = c.error;
    else if (!c.frame && out.error.empty())
      out.error = c.role + " camera " + c.cam->id() + ": no frame within " +
                  std::to_string(timeout.count()) + " ms";
    (&c == &m.cams[0] ? out.front : out.side) = std::move(c.frame);
    c.frame.reset();
    c.wanted = false;
  }
  return out;
}

bool LibcameraCameras::healthy() const {
  std::lock_guard lock(impl_->mutex);
  const int64_t now = monotonicNs();
  for (const auto& c : impl_->cams) {
    // A free-running camera completes a request every frame, a triggered one after each
    // trigger: wanted two seconds ago and nothing completed since is a device that stopped.
    if (c.error.empty() && c.armed_ns > c.last_completed_ns && now - c.armed_ns > 2'000'000'000)
      return false;
  }
  return true;
}

std::vector<std::string> LibcameraCameras::describe() const {
  std::vector<std::string> out;
  for (const auto& c : impl_->cams) {
    std::string locks;
    for (const auto& l : c.lockable)
      locks += (locks.empty() ? "" : " ") + l;
    out.push_back(c.role + ": " + c.cam->id() + ", " + std::to_string(c.width) + "x" +
                  std::to_string(c.height) + "-" + c.format.format.toString() + ", locks " +
                  (locks.empty() ? "nothing (the camera offers no such controls)" : locks));
  }
  return out;
}

}  // namespace bodybooth::camera
