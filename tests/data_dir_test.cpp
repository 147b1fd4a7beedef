// geardyn::data_dir(): $GEARDYN_DATA_DIR wins; a build-tree binary (this test) gets the source
// tree's data/. The installed cases (relative to <prefix>/bin, after copying the prefix) are
// checked by tests/install_test.cmake on the installed CLI.
#include "geardyn/data_dir.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <climits>
#include <cstdlib>
#include <string>

namespace {

std::string real(const std::string& p) {
  char buf[PATH_MAX];
  return ::realpath(p.c_str(), buf) ? std::string(buf) : p;
}

TEST(DataDir, EnvironmentVariableWins) {
  ASSERT_EQ(::setenv("GEARDYN_DATA_DIR", "/nonexistent/geardyn-data", 1), 0);
  EXPECT_EQ(geardyn::data_dir(), "/nonexistent/geardyn-data");
  ASSERT_EQ(::unsetenv("GEARDYN_DATA_DIR"), 0);
}

TEST(DataDir, EmptyEnvironmentVariableIsIgnored) {
  ASSERT_EQ(::setenv("GEARDYN_DATA_DIR", "", 1), 0);
  EXPECT_EQ(real(geardyn::data_dir()), real(GEARDYN_DATA_DIR));
  ASSERT_EQ(::unsetenv("GEARDYN_DATA_DIR"), 0);
}

TEST(DataDir, BuildTreeBinaryGetsTheSourceTreeData) {
  ASSERT_EQ(::unsetenv("GEARDYN_DATA_DIR"), 0);
  const std::string d = geardyn::data_dir();
  EXPECT_EQ(real(d), real(GEARDYN_DATA_DIR));
  struct stat st {};
  EXPECT_EQ(::stat((d + "/paper2022.toml").c_str(), &st), 0) << d;
}

}  // namespace
