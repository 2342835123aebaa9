#include "appliance/daemon/lines.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

namespace bodybooth::daemon {
namespace {
namespace fs = std::filesystem;

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The prompt command finds the step and why it is taken again in its environment, as
// written: a reason is text for the subject, never shell syntax.
TEST(CommandPrompterTest, TheCommandReadsTheStepAndTheReasonFromItsEnvironment) {
  const fs::path out = fs::temp_directory_path() / ("bodybooth-prompt-" + std::to_string(getpid()));
  CommandPrompter prompter({{"joint",
                             "printf '%s|%s' \"$BODYBOOTH_PROMPT_STEP\" "
                             "\"$BODYBOOTH_PROMPT_REASON\" > " +
                                 out.string()},
                            {"tpose", ""}});
  const std::string reason = "the left elbow is bent 24° (bend both elbows more); $(touch " +
                             out.string() + ".x) `id` \"quoted\"";
  prompter.prompt("joint", reason);
  EXPECT_EQ(slurp(out), "joint|" + reason);
  EXPECT_FALSE(fs::exists(out.string() + ".x"));
  prompter.prompt("joint", "");
  EXPECT_EQ(slurp(out), "joint|");
  prompter.prompt("tpose", "anything");  // no command: nothing runs
  prompter.prompt("arms_side", "");      // not configured: nothing runs
  fs::remove(out);
}

TEST(CommandPrompterTest, AFailingCommandIsNotFatal) {
  CommandPrompter prompter(std::map<std::string, std::string>{{"joint", "exit 3"}});
  EXPECT_NO_THROW(prompter.prompt("joint", "again"));
}

}  // namespace
}  // namespace bodybooth::daemon
