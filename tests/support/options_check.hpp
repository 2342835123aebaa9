// Options structs refuse a bad field in check() with std::invalid_argument naming it.
#pragma once

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

namespace bodybooth::testing_support {

// Expects `options.check()` to throw std::invalid_argument whose message names `field`.
template <class Options>
void expectRefusedNaming(const Options& options, const char* field) {
  try {
    options.check();
    ADD_FAILURE() << field << " was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
  }
}

}  // namespace bodybooth::testing_support
