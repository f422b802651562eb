// The tests' seeded draws: LOOM_SEED overrides a test's seed, and one seed always gives the same
// draws whatever the global std::rand state, so a printed seed reproduces a failure.
#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <optional>
#include <string>

#include "test_support.hpp"

namespace {

// Sets LOOM_SEED (or clears it) for one scope, restoring the caller's value afterwards.
class SeedEnvironment {
 public:
  explicit SeedEnvironment(const char* value) {
    if (const char* old = std::getenv("LOOM_SEED")) saved_ = old;
    if (value)
      setenv("LOOM_SEED", value, 1);
    else
      unsetenv("LOOM_SEED");
  }
  ~SeedEnvironment() {
    if (saved_)
      setenv("LOOM_SEED", saved_->c_str(), 1);
    else
      unsetenv("LOOM_SEED");
  }

 private:
  std::optional<std::string> saved_;
};

bool same_bits(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         std::memcmp(a.data(), b.data(), sizeof(double) * static_cast<std::size_t>(a.size())) == 0;
}

}  // namespace

TEST(TestSeed, LoomSeedOverridesTheFallback) {
  {
    SeedEnvironment env(nullptr);
    EXPECT_EQ(loom::test::test_seed(42), 42u);
  }
  {
    SeedEnvironment env("12345678901");
    EXPECT_EQ(loom::test::test_seed(42), 12345678901u);
  }
}

TEST(TestSeed, SameSeedGivesTheSameDrawsWhateverStdRandDoes) {
  const std::uint64_t seed = loom::test::test_seed(20261213);
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  auto draw = [&](unsigned global_state) {
    std::srand(global_state);  // the global generator Eigen's Random() would use
    for (int i = 0; i < 5; ++i) (void)std::rand();
    std::mt19937_64 rng(seed);
    Eigen::MatrixXd all(3, 3 + 1 + 4 * 2);
    all.leftCols<3>() = loom::test::random_matrix<Eigen::Matrix3d>(rng);
    all.col(3) = loom::test::random_matrix<Eigen::Vector3d>(rng);
    all.rightCols<8>() = loom::test::random_matrix<Eigen::MatrixXd>(rng, 3, 8, 2.0, 3.0);
    return all;
  };
  const Eigen::MatrixXd a = draw(1), b = draw(987654);
  EXPECT_TRUE(same_bits(a, b)) << a << "\n\n" << b;
  // The draws lie in their ranges and are not all equal.
  EXPECT_LE(a.leftCols<4>().cwiseAbs().maxCoeff(), 1.0);
  EXPECT_GE(a.rightCols<8>().minCoeff(), 2.0);
  EXPECT_LT(a.rightCols<8>().maxCoeff(), 3.0);
  EXPECT_NE(a(0, 0), a(1, 0));
  // Another seed, other draws.
  std::mt19937_64 other(seed + 1);
  EXPECT_FALSE(same_bits(a.leftCols<3>(), loom::test::random_matrix<Eigen::Matrix3d>(other)));
  // A dynamic vector takes its length.
  std::mt19937_64 rng(seed);
  EXPECT_EQ(loom::test::random_matrix<Eigen::VectorXd>(rng, 300).size(), 300);
}
