// bodybooth-appliance: the appliance's command line. `process` turns a capture directory
// into a scan package.
#include <CLI/CLI.hpp>
#include <filesystem>
#include <iomanip>
#include <iostream>

#include "appliance/pipeline/process_capture.hpp"
#include "common/log/log.hpp"
#include "common/sys/memory.hpp"

namespace {
namespace fs = std::filesystem;
using namespace bodybooth;

int runProcess(const fs::path& capture, const fs::path& out, bool keep_colour) {
  if (!fs::is_directory(capture)) {
    std::cerr << "bodybooth-appliance process: capture directory " << capture
              << " does not exist or is not a directory\n";
    return 2;
  }
  pipeline::PipelineOptions options;
  options.keep_colour = keep_colour;
  std::vector<scan::StepError> load_errors;
  const pipeline::CaptureImages images = pipeline::loadCapture(capture, load_errors);
  const scan::Manifest m = pipeline::processCapture(images, out, options, load_errors);

  std::cout << "scan " << m.scan_id << " → " << fs::absolute(out).string() << "\n";
  for (const auto& [id, view] : m.views) {
    std::cout << "  " << std::left << std::setw(10) << scan::viewName(id) << " "
              << (view.error ? "FAILED" : "ok    ") << " " << std::setw(3) << view.joints.size()
              << " points";
    if (!view.overlay.empty())
      std::cout << "  overlay " << view.overlay;
    std::cout << "\n";
  }
  if (!m.body.empty()) {
    std::cout << "  body (front camera px):";
    for (const auto& [name, value] : m.body) {
      std::cout << " " << name << "=" << std::fixed << std::setprecision(1) << value;
    }
    std::cout << "\n";
  }
  for (const scan::StepError& e : m.errors) {
    std::cerr << "error: " << e.step << ": " << e.reason << "\n";
  }
  if (!m.ok()) {
    std::cerr << "bodybooth-appliance process: " << m.errors.size()
              << " step(s) failed; partial outputs kept in " << out.string() << "\n";
    return 1;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  sys::retainFreedMemory();
  CLI::App app{"bodybooth appliance: capture, segment and locate joints on the booth computer"};
  app.set_version_flag("--version", std::string("bodybooth-appliance ") + BODYBOOTH_VERSION);
  app.require_subcommand(1);
  std::string log_levels;
  app.add_option("--log", log_levels, "log levels, e.g. 'pipeline=debug,*=warning'");

  fs::path capture;
  fs::path out;
  bool no_colour = false;
  CLI::App* process =
      app.add_subcommand("process",
                         "turn a capture directory (images/background_*.jpg, tpose_*, joint_front, "
                         "armsside_front) into a scan package");
  process->add_option("--capture", capture, "capture directory")->required();
  process->add_option("--out", out, "scan package directory to write")->required();
  process->add_flag("--no-colour", no_colour, "do not ship colour images (privacy setting)");

  CLI11_PARSE(app, argc, argv);
  try {
    if (!log_levels.empty())
      log::setLogLevels(log_levels);
    if (*process)
      return runProcess(capture, out, !no_colour);
  } catch (const std::exception& e) {
    std::cerr << "bodybooth-appliance: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
