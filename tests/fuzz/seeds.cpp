// Writes a few valid frames and scan packages as the fuzzers' starting corpora.
#include <fstream>
#include <iostream>

#include "common/scan/manifest.hpp"
#include "common/wire/package.hpp"

int main(int argc, char** argv) {
  using namespace bodybooth;
  namespace v1 = wire::v1;
  if (argc != 3) {
    std::cerr << "usage: wire_fuzz_seeds FRAME_DIR PACKAGE_DIR\n";
    return 2;
  }
  scan::Manifest m;
  m.scan_id = scan::newScanId();
  v1::ScanPackage p;
  p.set_scan_id(m.scan_id);
  auto* f = p.add_files();
  f->set_name("manifest.json");
  f->set_data(scan::toJson(m));
  f = p.add_files();
  f->set_name("raw/front.jpg");
  f->set_data("jpeg");
  std::ofstream(std::string(argv[2]) + "/valid") << p.SerializeAsString();
  std::vector<v1::Frame> frames(4);
  frames[0].mutable_hello()->set_booth_id("booth-1");
  *frames[1].mutable_package() = p;
  frames[2].mutable_ack()->set_scan_id(m.scan_id);
  frames[3].mutable_request()->mutable_set_parameter()->set_key("scan.countdown_ms");
  std::string all;
  for (size_t i = 0; i < frames.size(); ++i) {
    const std::string bytes = wire::encodeFrame(frames[i]);
    std::ofstream(std::string(argv[1]) + "/frame" + std::to_string(i)) << bytes;
    all += bytes;
  }
  std::ofstream(std::string(argv[1]) + "/stream") << all;
  return 0;
}
