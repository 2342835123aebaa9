// Console passwords: scrypt as RFC 7914 specifies it (its own test vector), salted, and the
// users file that holds them.
#include "host/web/password.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <fstream>

#include "host/web/users.hpp"

namespace bodybooth::web {
namespace {
namespace fs = std::filesystem;

TEST(PasswordTest, VerifiesRfc7914sOwnTestVector) {
  // RFC 7914 §12: scrypt(P="pleaseletmein", S="SodiumChloride", N=16384, r=8, p=1); its first
  // 32 bytes (PBKDF2's blocks are independent, so a 32-byte key is the 64-byte one's start).
  const std::string rfc =
      "$scrypt$ln=14,r=8,p=1$U29kaXVtQ2hsb3JpZGU=$cCO9yzr9c0hGHAbNgf046/2o+7qQT44+qbVD9lRdofI=";
  EXPECT_TRUE(verifyPassword("pleaseletmein", rfc));
  EXPECT_FALSE(verifyPassword("pleaseletmeIn", rfc));
}

TEST(PasswordTest, EachHashIsSaltedAndVerifiesOnlyItsPassword) {
  const ScryptCost quick{12, 8, 1};
  const std::string a = hashPassword("correct horse", quick);
  const std::string b = hashPassword("correct horse", quick);
  EXPECT_NE(a, b);  // a fresh salt each time
  EXPECT_EQ(a.rfind("$scrypt$ln=12,r=8,p=1$", 0), 0u) << a;
  EXPECT_TRUE(verifyPassword("correct horse", a));
  EXPECT_TRUE(verifyPassword("correct horse", b));
  EXPECT_FALSE(verifyPassword("correct horse ", a));
  EXPECT_FALSE(verifyPassword("", a));
  EXPECT_EQ(hashPassword("x").rfind("$scrypt$ln=15,r=8,p=1$", 0), 0u);  // the default cost
}

TEST(PasswordTest, AMalformedHashIsAnErrorThatSaysWhat) {
  for (const auto& [hash, says] : std::vector<std::pair<std::string, std::string>>{
           {"plain", "not of the form"},
           {"$bcrypt$ln=14,r=8,p=1$AAAAAAAAAAA=$AAAA", "not of the form"},
           {"$scrypt$r=8,p=1$U29kaXVtQ2hsb3JpZGU=$AAAA", "no ln"},
           {"$scrypt$ln=40,r=8,p=1$U29kaXVtQ2hsb3JpZGU=$AAAA", "out of range"},
           {"$scrypt$ln=14,r=8,p=1$U29k*XVtQ2hsb3JpZGU=$AAAA", "salt is not base64"},
           {"$scrypt$ln=14,r=8,p=1$U29kaXVtQ2hsb3JpZGU=$AAAA", "hash has 3 bytes"}}) {
    try {
      verifyPassword("x", hash);
      ADD_FAILURE() << hash << " was read";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(says), std::string::npos) << e.what();
    }
  }
}

class UsersTest : public ::testing::Test {
 protected:
  void SetUp() override {
    file_ = fs::temp_directory_path() / ("bodybooth-users-" + std::to_string(::getpid()));
    fs::remove(file_);
  }
  void TearDown() override { fs::remove(file_); }
  fs::path file_;
};

TEST_F(UsersTest, AddsReplacesAndRemovesUsersInAFileOnlyTheOwnerReads) {
  EXPECT_TRUE(readUsers(file_).empty());  // no file: no users
  addUser(file_, "kiosk.operator", Role::Operator, "first");
  addUser(file_, "lab-admin", Role::Admin, "second");
  struct stat st {};
  ASSERT_EQ(::stat(file_.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  auto users = readUsers(file_);
  ASSERT_EQ(users.size(), 2u);
  EXPECT_EQ(users["kiosk.operator"].role, Role::Operator);
  EXPECT_TRUE(verifyPassword("first", users["kiosk.operator"].hash));
  std::ifstream text(file_);
  const std::string all((std::istreambuf_iterator<char>(text)), {});
  EXPECT_EQ(all.find("first"), std::string::npos);  // only the hash is kept
  addUser(file_, "kiosk.operator", Role::Viewer, "third");
  users = readUsers(file_);
  EXPECT_EQ(users["kiosk.operator"].role, Role::Viewer);
  EXPECT_TRUE(verifyPassword("third", users["kiosk.operator"].hash));
  EXPECT_FALSE(verifyPassword("first", users["kiosk.operator"].hash));
  EXPECT_TRUE(removeUser(file_, "kiosk.operator"));
  EXPECT_FALSE(removeUser(file_, "kiosk.operator"));
  EXPECT_EQ(readUsers(file_).size(), 1u);
  EXPECT_FALSE(fs::exists(file_.string() + ".tmp"));
}

TEST_F(UsersTest, BadNamesPasswordsAndLinesAreRefusedByName) {
  EXPECT_THROW(addUser(file_, "", Role::Viewer, "x"), UserError);
  EXPECT_THROW(addUser(file_, "two words", Role::Viewer, "x"), UserError);
  EXPECT_THROW(addUser(file_, std::string(65, 'a'), Role::Viewer, "x"), UserError);
  EXPECT_THROW(addUser(file_, "kiosk.operator", Role::Viewer, ""), UserError);
  std::ofstream(file_) << "# comment\nkiosk.operator operator "
                          "$scrypt$ln=12,r=8,p=1$a$b\nlab-viewer boss $scrypt$x\n";
  try {
    readUsers(file_);
    ADD_FAILURE() << "a bad role was read";
  } catch (const UserError& e) {
    EXPECT_NE(std::string(e.what()).find(file_.string() + ":3:"), std::string::npos) << e.what();
  }
  EXPECT_EQ(parseRole("admin"), Role::Admin);
  EXPECT_FALSE(parseRole("root"));
}

}  // namespace
}  // namespace bodybooth::web
