// Tests of etopt/error.hpp: the hierarchy and the context numerical_failure carries.
#include "etopt/error.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <type_traits>

namespace {

TEST(Error, HierarchyAndContext) {
  static_assert(std::is_base_of_v<std::runtime_error, etopt::error>);
  static_assert(std::is_base_of_v<etopt::error, etopt::invalid_model>);
  static_assert(std::is_base_of_v<etopt::error, etopt::numerical_failure>);
  try {
    throw etopt::numerical_failure("x21: non-finite state at t = 1.5", "x21", 1.5);
  } catch (const etopt::error& e) {
    EXPECT_EQ(std::string(e.what()), "x21: non-finite state at t = 1.5");
    const auto* nf = dynamic_cast<const etopt::numerical_failure*>(&e);
    ASSERT_NE(nf, nullptr);
    EXPECT_EQ(nf->who(), "x21");
    EXPECT_EQ(nf->time(), 1.5);
  }
  EXPECT_THROW(throw etopt::invalid_model("bad"), std::runtime_error);
}

}  // namespace
