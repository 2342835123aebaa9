// bodybooth-host: the host's command line. `calibrate` calibrates the two booth cameras from
// one image of the cube each; `reconstruct` turns scan directories into body models; `track`
// follows the arm joints through a video; `animate` drives a model by tracked angles; `serve`
// receives scans from booths and reconstructs them.
#include <pthread.h>
#include <systemd/sd-daemon.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <thread>
#include <vector>

#include "common/camera/camera.hpp"
#include "common/image/image_file.hpp"
#include "common/scan/scan_dir.hpp"
#include "common/sys/memory.hpp"
#include "host/calib/calibrate.hpp"
#include "host/motion/animate.hpp"
#include "host/motion/track.hpp"
#include "host/pipeline/reconstruct_scan.hpp"
#include "host/server/control.hpp"
#include "host/server/server.hpp"
#include "host/web/users.hpp"

namespace {
namespace fs = std::filesystem;
using namespace bodybooth;

void report(const calib::CameraCalibration& c) {
  double worst = 0;
  std::string worst_name;
  for (const auto& r : c.residuals) {
    const double e = std::hypot(r.du, r.dv);
    if (e > worst) {
      worst = e;
      worst_name = r.name;
    }
  }
  std::printf("%s camera: %zu marks, RMS %.3f px (worst %.3f px at %s)\n", c.camera.c_str(),
              c.residuals.size(), c.rms_px, worst, worst_name.c_str());
  std::printf("  f %.2f px, k1 %.5f%s, centre (%.4f, %.4f, %.4f) m\n", c.k(0, 0), c.distortion[0],
              c.k1_significant ? "" : " (not significant: fixed)", c.centre_world.x(),
              c.centre_world.y(), c.centre_world.z());
  std::printf("  linear stage (Tsai): f %.2f px, sx %.4f\n", c.linear.f_px, c.linear.sx);
  std::printf("  OpenCV cross-check: f %.2f px (%+.2f %%), centre %.1f mm away, RMS %.3f px\n",
              c.opencv_f_px, 100.0 * (c.opencv_f_px - c.k(0, 0)) / c.k(0, 0),
              1000.0 * (c.opencv_centre_world - c.centre_world).norm(), c.opencv_rms_px);
}

std::string summaryLine(const pipeline::ScanReport& r) {
  char line[512];
  if (!r.ok) {
    std::snprintf(line, sizeof line, "FAILED %s: %s", r.dir.string().c_str(), r.error.c_str());
    return line;
  }
  const auto& m = r.measurements;
  std::snprintf(line, sizeof line,
                "ok     %s: %.2f s, stature %.0f mm, span %.0f mm, chest %.0f mm, waist %.0f "
                "mm, IoU front %.3f side %.3f",
                r.dir.string().c_str(), r.seconds, 1000 * m.stature_m, m.lengths_mm.at("arm_span"),
                m.girths.at("chest").value_mm, m.girths.at("waist").value_mm, r.iou_front,
                r.iou_side);
  return line;
}

// Reconstructs every scan on `jobs` threads; one line per scan on stdout as it finishes, a
// progress bar on stderr when that is a terminal. Returns the number of failed scans.
int reconstructAll(const std::vector<fs::path>& dirs, const fs::path& cameras_path, int jobs) {
  const auto cameras = camera::readCameras(cameras_path);
  pipeline::ReconstructOptions options;
  options.calibration_id = camera::readCalibrationId(cameras_path);
  const bool bar = isatty(STDERR_FILENO) != 0;
  std::atomic<size_t> next{0};
  std::mutex io;
  size_t done = 0;
  int failed = 0;
  auto worker = [&] {
    for (size_t i = next++; i < dirs.size(); i = next++) {
      const pipeline::ScanReport r = pipeline::reconstructScan(dirs[i], cameras, options);
      const std::lock_guard lock(io);
      ++done;
      failed += r.ok ? 0 : 1;
      if (bar)
        std::fprintf(stderr, "\r\033[K");
      std::printf("%s\n", summaryLine(r).c_str());
      for (const std::string& f : r.flags)
        std::printf("       flagged: %s\n", f.c_str());
      std::fflush(stdout);
      if (bar) {
        constexpr int kWidth = 30;
        const int filled = static_cast<int>(kWidth * done / dirs.size());
        std::fprintf(stderr, "[%s%s] %zu/%zu scans, %d failed", std::string(filled, '#').c_str(),
                     std::string(kWidth - filled, ' ').c_str(), done, dirs.size(), failed);
        std::fflush(stderr);
      }
    }
  };
  {
    std::vector<std::jthread> pool;
    for (int t = 0; t < std::max(1, std::min<int>(jobs, static_cast<int>(dirs.size()))); ++t)
      pool.emplace_back(worker);
  }
  if (bar)
    std::fprintf(stderr, "\n");
  std::printf("%zu scans: %zu reconstructed, %d failed\n", dirs.size(), dirs.size() - failed,
              failed);
  return failed;
}

// A tracking run's request: the person's tracking model from a scan directory and the limits.
struct TrackingArgs {
  fs::path scan_dir;
  unsigned frames = 0;
  double seconds = 0;
};

void fillTracking(wire::v1::StartTracking& t, const TrackingArgs& a) {
  if (a.scan_dir.empty())
    throw std::runtime_error("booth track: give --scan SCANDIR (the person's scan)");
  if (a.frames == 0 && a.seconds <= 0)
    throw std::runtime_error("booth track: give --frames N or --seconds S");
  const scan::Manifest manifest = motion::readScan(a.scan_dir);
  const vision::TrackingModel m = motion::trackingModel(manifest, a.scan_dir);
  wire::v1::TrackingModel* w = t.mutable_model();
  w->set_scan_id(manifest.scan_id);
  w->set_width(static_cast<uint32_t>(m.width));
  w->set_height(static_cast<uint32_t>(m.height));
  for (size_t i = 0; i < 2; ++i) {
    const vision::ArmModel& arm = m.arms[i];
    wire::v1::TrackedArm* out = i == 0 ? w->mutable_left() : w->mutable_right();
    out->set_shoulder_x(arm.shoulder.x());
    out->set_shoulder_y(arm.shoulder.y());
    out->set_upper_px(arm.upper_px);
    out->set_lower_px(arm.lower_px);
    out->set_hand_px(arm.hand_px);
    out->set_outward(arm.outward);
    out->set_upper_offset_px(arm.upper_offset_px);
    out->set_fore_offset_px(arm.fore_offset_px);
  }
  w->set_neck_x(m.neck.x());
  w->set_neck_y(m.neck.y());
  w->set_head_top_x(m.head_top.x());
  w->set_head_top_y(m.head_top.y());
  if (m.legs) {
    wire::v1::LegsBand* legs = w->mutable_legs();
    legs->set_top_row(static_cast<uint32_t>(m.legs->top_row));
    legs->set_bottom_row(static_cast<uint32_t>(m.legs->bottom_row));
    legs->set_middle_x(m.legs->middle_x);
    legs->set_width(m.legs->width);
  }
  t.set_max_frames(a.frames);
  t.set_duration_ms(static_cast<uint32_t>(std::lround(a.seconds * 1000)));
}

int controlCommand(const fs::path& socket, bool list_booths, bool list_scans,
                   const std::string& erase_id, const std::string& booth_id,
                   const std::string& action, const std::vector<std::string>& args,
                   const TrackingArgs& tracking) {
  wire::v1::ControlRequest req;
  if (list_booths) {
    req.mutable_list_booths();
  } else if (!erase_id.empty()) {
    req.mutable_erase_scan()->set_scan_id(erase_id);
  } else if (list_scans) {
    req.mutable_list_scans();
  } else {
    wire::v1::BoothRequest* b = req.mutable_booth();
    b->set_booth_id(booth_id);
    if (action == "set") {
      if (args.size() != 2)
        throw std::runtime_error("booth " + booth_id + " set: give KEY VALUE");
      b->mutable_request()->mutable_set_parameter()->set_key(args[0]);
      b->mutable_request()->mutable_set_parameter()->set_value(args[1]);
    } else if (!args.empty()) {
      throw std::runtime_error("booth " + booth_id + " " + action + " takes no arguments");
    } else if (action == "status") {
      b->mutable_request()->mutable_status();
    } else if (action == "refresh") {
      b->mutable_request()->mutable_refresh_background();
    } else if (action == "track") {
      fillTracking(*b->mutable_request()->mutable_start_tracking(), tracking);
    } else {
      b->mutable_request()->mutable_start_scan();
    }
  }
  // A tracking run lasts its limit (at least a frame a second assumed), then answers.
  const auto timeout =
      std::chrono::seconds(200) + std::chrono::seconds(static_cast<long>(
                                      tracking.seconds > 0 ? tracking.seconds : tracking.frames));
  const wire::v1::ControlReply r = server::control(socket, req, timeout);
  if (!r.ok()) {
    std::cerr << "bodybooth-host: " << r.message() << "\n";
    return 1;
  }
  for (const std::string& b : r.booths()) {
    std::printf("%s\n", b.c_str());
  }
  for (const auto& s : r.scans()) {
    std::printf("%s  %-12s  %-14s  %s\n", s.scan_id().c_str(), s.booth_id().c_str(),
                s.status().c_str(), s.error().c_str());
    if (!s.flags().empty())
      std::printf("    flagged: %s\n", s.flags().c_str());
  }
  if (req.has_erase_scan())
    std::printf("%s\n", r.message().c_str());
  if (req.has_booth()) {
    if (!r.message().empty())
      std::printf("%s\n", r.message().c_str());
    if (action == "status") {
      const auto& st = r.reply().status();
      std::printf("booth %s: %s, %u scans, %u waiting in the spool, last %s%s\n",
                  st.booth_id().c_str(), st.state().c_str(), st.scans(), st.spooled(),
                  st.last_outcome().c_str(),
                  st.last_error().empty() ? "" : (": " + st.last_error()).c_str());
      std::printf("running configuration:\n%s", st.config_yaml().c_str());
    }
  }
  return 0;
}

int serveBooths(const fs::path& config_path) {
  // SIGTERM and SIGINT stop it; the pending scans stay "received" and are done next start.
  // SIGHUP reads the TLS files again (a new revocation list). They are blocked before any
  // thread starts, so that only the waiter below takes them.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGTERM);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGHUP);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);
  std::signal(SIGPIPE, SIG_IGN);  // a peer gone mid-write is an error code, not our end
  const server::ServerConfig config = server::loadServerConfig(config_path);
  server::ScanStore store(config.store_dir);
  server::Server srv(config, store);
  std::thread waiter([&] {
    for (;;) {
      int sig = 0;
      sigwait(&stop_signals, &sig);
      if (sig == SIGHUP) {
        srv.reload();
        continue;
      }
      srv.stop();
      return;
    }
  });
  std::printf("serving booths on %s:%u, scan store %s\n", config.listen_address.c_str(), srv.port(),
              fs::absolute(config.store_dir).string().c_str());
  if (config.web.enabled)
    std::printf("console on https://%s:%u/\n", config.web.listen_address.c_str(), srv.webPort());
  std::fflush(stdout);
  sd_notifyf(0, "READY=1\nSTATUS=serving on port %u", srv.port());
  srv.run();
  sd_notify(0, "STOPPING=1");
  // Wake the waiter when the server stopped by itself (exit_after_scans).
  pthread_kill(waiter.native_handle(), SIGTERM);
  waiter.join();
  return 0;
}

}  // namespace

// `users add NAME --role R` (the password on stdin: one line, or all of a pipe), `users
// remove NAME`, `users list`, on the users file host.yaml names.
int usersCommand(const fs::path& config_path, const std::string& action, const std::string& name,
                 const std::string& role_name) {
  const server::ServerConfig config = server::loadServerConfig(config_path);
  const fs::path file = config.web.users.empty() ? config.store_dir / "users" : config.web.users;
  if (action == "list") {
    for (const auto& [user, u] : web::readUsers(file))
      std::printf("%-24s %s\n", user.c_str(), web::roleName(u.role));
    return 0;
  }
  if (name.empty())
    throw std::runtime_error("users " + action + ": give the user's name");
  if (action == "remove") {
    if (!web::removeUser(file, name))
      throw std::runtime_error("users remove: no user " + name + " in " + file.string());
    std::printf("user %s removed from %s\n", name.c_str(), file.string().c_str());
    return 0;
  }
  const auto role = web::parseRole(role_name);
  if (!role)
    throw std::runtime_error("users add: --role must be viewer, operator or admin, not \"" +
                             role_name + "\"");
  if (isatty(STDIN_FILENO))
    std::fprintf(stderr, "password for %s: ", name.c_str());
  std::string password;
  std::getline(std::cin, password);
  if (!password.empty() && password.back() == '\r')
    password.pop_back();
  web::addUser(file, name, *role, password);
  std::printf("user %s (%s) written to %s\n", name.c_str(), web::roleName(*role),
              file.string().c_str());
  return 0;
}

int main(int argc, char** argv) {
  sys::retainFreedMemory();
  CLI::App app{"bodybooth host: calibrate the booth, reconstruct and measure bodies"};
  app.set_version_flag("--version", std::string("bodybooth-host ") + BODYBOOTH_VERSION);
  app.require_subcommand(1);

  fs::path cube_path, front, side, out;
  CLI::App* calibrate = app.add_subcommand(
      "calibrate", "calibrate the front and side cameras from one image of the cube each");
  calibrate->add_option("--cube", cube_path, "cube file (mark ids, faces, centres)")->required();
  calibrate->add_option("--front", front, "front camera image of the cube")->required();
  calibrate->add_option("--side", side, "side camera image of the cube")->required();
  calibrate->add_option("--out", out, "camera file to write")->required();

  std::vector<fs::path> scans;
  fs::path cameras_path;
  int jobs = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  CLI::App* reconstruct = app.add_subcommand(
      "reconstruct",
      "reconstruct scan directories into model.wrl, model.glb, measurements.json and previews");
  reconstruct->add_option("scans", scans, "scan directories (bodybooth-appliance process --out)")
      ->required();
  reconstruct->add_option("--cameras", cameras_path, "camera file from `calibrate`")->required();
  reconstruct->add_option("--jobs", jobs, "scans reconstructed in parallel")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();

  motion::TrackRequest track_req;
  CLI::App* track =
      app.add_subcommand("track",
                         "track the arm joints in a video or frame directory (thesis §7.2); writes "
                         "angles.csv, angles.json and overlay PNGs");
  track->add_option("--scan", track_req.scan_dir, "the person's scan directory")->required();
  track->add_option("--background", track_req.background, "the empty booth, front camera")
      ->required();
  track->add_option("--video", track_req.video, "a video file or a directory of frames")
      ->required();
  track->add_option("--out", track_req.out_dir, "output directory")->required();
  bool raw_angles = false;
  track->add_flag("--no-smoothing", raw_angles,
                  "each frame's own angles, without the [1 2 1] smoothing over its neighbours "
                  "(as a booth's tracking mode streams them)");

  motion::AnimateRequest anim;
  CLI::App* animate = app.add_subcommand(
      "animate",
      "drive a scan's model by tracked joint angles: an animated VRML97, an animated "
      "skinned glTF and, with "
      "--video, the posed model drawn over every frame");
  animate->add_option("--scan", anim.scan_dir, "the person's scan directory")->required();
  animate->add_option("--cameras", anim.cameras, "camera file from `calibrate`")->required();
  animate->add_option("--angles", anim.angles, "angles.csv from `track`")->required();
  animate->add_option("--out", anim.out_dir, "output directory")->required();
  animate->add_option("--video", anim.video, "the video or frame directory the angles came from");
  animate->add_option("--fps", anim.fps, "frames per second of the animation")
      ->check(CLI::Range(0.1, 1000.0))
      ->capture_default_str();

  fs::path serve_config = "/etc/bodybooth/host.yaml";
  CLI::App* serve = app.add_subcommand(
      "serve",
      "serve booths: receive their scans over TLS into the scan store and reconstruct each one");
  serve->add_option("--config", serve_config, "configuration file (commented YAML)")
      ->capture_default_str();

  CLI::App* users = app.add_subcommand(
      "users",
      "the web console's users: add NAME --role viewer|operator|admin (the password on stdin), "
      "remove NAME, list");
  std::string users_action, user_name, user_role;
  users->add_option("action", users_action, "add, remove or list")
      ->required()
      ->check(CLI::IsMember({"add", "remove", "list"}));
  users->add_option("name", user_name, "the user's name");
  users->add_option("--role", user_role, "add: viewer, operator or admin");
  users->add_option("--config", serve_config, "the server's configuration (its web.users file)")
      ->capture_default_str();

  fs::path control_socket = "/run/bodybooth/host.sock";
  CLI::App* booths = app.add_subcommand("booths", "list the booths connected to the host server");
  CLI::App* scans_cmd = app.add_subcommand(
      "scans",
      "list the scans in the host server's store, with their status; `scans erase ID` erases "
      "one (its files, derived files and index entry; a booth sending it again is refused)");
  std::string scans_action, erase_id;
  scans_cmd->add_option("action", scans_action, "erase")->check(CLI::IsMember({"erase"}));
  scans_cmd->add_option("id", erase_id, "the scan id to erase");
  std::string booth_id, action;
  std::vector<std::string> action_args;
  TrackingArgs tracking;
  CLI::App* booth = app.add_subcommand(
      "booth",
      "ask a connected booth: status | refresh (background plates) | scan | set KEY VALUE "
      "(a bodyboothd.yaml key, e.g. segmentation.chroma_threshold 9.5) | track --scan SCANDIR "
      "--frames N|--seconds S (joint angles streamed to the host's store as they are measured)");
  booth->add_option("id", booth_id, "the booth's appliance_id")->required();
  booth->add_option("action", action, "status, refresh, scan, set or track")
      ->required()
      ->check(CLI::IsMember({"status", "refresh", "scan", "set", "track"}));
  booth->add_option("args", action_args, "KEY VALUE for set");
  booth->add_option("--scan", tracking.scan_dir, "track: the person's scan directory");
  booth->add_option("--frames", tracking.frames, "track: stop after this many frames");
  booth->add_option("--seconds", tracking.seconds, "track: stop after this long")
      ->check(CLI::NonNegativeNumber);
  for (CLI::App* c : {booths, scans_cmd, booth})
    c->add_option("--control", control_socket, "the server's control socket")
        ->capture_default_str();

  CLI11_PARSE(app, argc, argv);
  try {
    if (*serve)
      return serveBooths(serve_config);
    if (*users)
      return usersCommand(serve_config, users_action, user_name, user_role);
    if (*booths || *scans_cmd || *booth) {
      if (scans_action == "erase" && erase_id.empty())
        throw std::runtime_error("scans erase: give the scan id");
      if (scans_action.empty() && !erase_id.empty())
        throw std::runtime_error("scans: " + erase_id + ": say what to do with it (erase)");
      return controlCommand(control_socket, booths->parsed(), scans_cmd->parsed(), erase_id,
                            booth_id, action, action_args, tracking);
    }
    if (*calibrate) {
      const calib::Cube cube = calib::loadCube(cube_path);
      std::vector<calib::CameraCalibration> cameras;
      cameras.push_back(calib::calibrateFromImage(cube, "front", front));
      cameras.push_back(calib::calibrateFromImage(cube, "side", side));
      for (const auto& c : cameras)
        report(c);
      scan::writeFileAtomic(out, calib::camerasJson(cameras));
      // Each cube image with its marks, for the console's calibration page.
      for (const auto& [c, image] : {std::pair{&cameras[0], front}, std::pair{&cameras[1], side}}) {
        const fs::path marks = camera::marksImagePath(out, c->camera);
        scan::writeJpeg(marks, calib::drawMarks(image::readImage(image), *c));
      }
      std::printf(
          "cameras written to %s\ncalibration_id: %s (set it in each booth's "
          "bodyboothd.yaml)\n",
          fs::absolute(out).string().c_str(), camera::readCalibrationId(out).c_str());
    }
    if (*track) {
      track_req.smooth = !raw_angles;
      const motion::TrackResult r = motion::track(track_req);
      std::printf("%zu frames tracked, %d of %zu joint readings lost; written to %s\n",
                  r.frames.size(), r.lost_joints, 6 * r.frames.size(),
                  fs::absolute(track_req.out_dir).string().c_str());
      // Where the person stood against the scan: the operator sees whether the shoulders
      // followed the body.
      std::vector<double> shifts;
      for (const motion::FrameAngles& f : r.frames)
        if (f.legs_shift_px)
          shifts.push_back(*f.legs_shift_px);
      if (shifts.empty()) {
        std::printf(
            "no legs' band measured (none seen, or the scan has none): the shoulders "
            "stayed where the scan saw them\n");
      } else {
        const auto [lo, hi] = std::ranges::minmax(shifts);
        std::printf(
            "the legs were seen in %zu of %zu frames, %+.1f to %+.1f px sideways of the "
            "scan's\n",
            shifts.size(), r.frames.size(), lo, hi);
      }
    }
    if (*animate) {
      const motion::AnimateResult r = motion::animateScan(anim);
      std::printf("%zu frames animated in %s and %s", r.frames,
                  fs::absolute(anim.out_dir / "animation.wrl").string().c_str(),
                  fs::absolute(anim.out_dir / "animation.glb").string().c_str());
      if (r.overlays > 0)
        std::printf(", %zu posed overlays in %s", r.overlays,
                    fs::absolute(anim.out_dir / "posed").string().c_str());
      std::printf("\n");
    }
    if (*reconstruct)
      return reconstructAll(scans, cameras_path, jobs) == 0 ? 0 : 1;
  } catch (const std::exception& e) {
    std::cerr << "bodybooth-host: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
