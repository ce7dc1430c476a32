#include "bellman/worlds/petsc_binary.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <bit>
#include <cstdint>
#include <string>

#include "bellman/mdp/base/error.h"
#include "bellman/tests/random_mdp.h"
#include "bellman/worlds/frozen_lake.h"

namespace bellman {
namespace {

using ::testing::HasSubstr;

// Big-endian bytes written out by shifts, sharing nothing with the writer.
void Append(std::string& out, uint64_t value, int bytes) {
  for (int i = bytes - 1; i >= 0; --i) {
    out += static_cast<char>(value >> (8 * i));
  }
}
void AppendDouble(std::string& out, double value) {
  Append(out, std::bit_cast<uint64_t>(value), 8);
}

struct Files {
  std::string sidecar, matrix, rewards;
};

Files Write(const Mdp& mdp, std::optional<double> discount = {}) {
  Files files;
  WritePetscMatrix(mdp, [&](std::string_view p) { files.matrix.append(p); });
  WritePetscRewards(mdp, [&](std::string_view p) { files.rewards.append(p); });
  files.sidecar = WritePetscSidecar(mdp, discount, PetscPathsOf("m.petsc"));
  return files;
}

std::string ErrorOf(const Files& files) {
  try {
    ParsePetscMdp(files.sidecar, files.matrix, files.rewards, "m.petsc");
  } catch (const InvalidInput& error) {
    return error.what();
  }
  return "no error";
}

// PETSc's layout (MatView, VecView) for that example, rows s*A + a.
TEST(PetscBinary, WritesPetscsLayout) {
  const Files files = Write(testing::StorageExample());
  std::string matrix;
  for (const uint64_t word : {1211216, 4, 2, 3}) Append(matrix, word, 4);
  for (const uint64_t length : {2, 1, 0, 0}) Append(matrix, length, 4);
  for (const uint64_t column : {0, 1, 1}) Append(matrix, column, 4);
  for (const double p : {0.25, 0.75, 1.0}) AppendDouble(matrix, p);
  EXPECT_EQ(files.matrix, matrix);
  std::string rewards;
  Append(rewards, 1211214, 4);
  Append(rewards, 4, 4);
  // r(0,0) = 0.75, r(0,1) = -1, the terminal state's 0 and 0.
  for (const double r : {0.75, -1.0, 0.0, 0.0}) AppendDouble(rewards, r);
  EXPECT_EQ(files.rewards, rewards);
  EXPECT_EQ(files.sidecar,
            "{\n  \"format\": \"bellman-petsc\",\n  \"version\": 1,\n  "
            "\"states\": 2,\n  \"actions\": 2,\n  \"matrix\": \"m.P\",\n  "
            "\"rewards\": \"m.r\",\n  \"terminal\": [1],\n  \"start\": [[0,"
            "1.0]],\n  \"state_names\": [\"s0\",\"s1\"],\n  "
            "\"action_names\": [\"a0\",\"a1\"]\n}\n");
}

// The lake's probabilities and expected rewards are exact in binary, so its
// files read back and written again are the same bytes, and the model is
// the lake with r(s,a) on every outcome.
TEST(PetscBinary, ALakeRoundTripsExactly) {
  const Mdp lake = BuildFrozenLake(FrozenLake8x8Map());
  const Files files = Write(lake, 0.9);
  const ModelFile back =
      ParsePetscMdp(files.sidecar, files.matrix, files.rewards, "m.petsc");
  EXPECT_EQ(back.discount, 0.9);
  const Files again = Write(back.mdp, back.discount);
  EXPECT_EQ(again.matrix, files.matrix);
  EXPECT_EQ(again.rewards, files.rewards);
  EXPECT_EQ(again.sidecar, files.sidecar);
  ASSERT_EQ(back.mdp.num_entries(), lake.num_entries());
  for (int s = 0; s < lake.num_states(); ++s) {
    EXPECT_EQ(back.mdp.is_terminal(s), lake.is_terminal(s));
    for (int a = 0; a < lake.num_actions(); ++a) {
      EXPECT_EQ(back.mdp.expected_reward(s, a), lake.expected_reward(s, a));
    }
  }
}

TEST(PetscBinary, ReadsATerminalStatesSelfLoop) {
  // State 1's rows as tools without a terminal flag write them.
  std::string matrix;
  for (const uint64_t word : {1211216, 4, 2, 5}) Append(matrix, word, 4);
  for (const uint64_t length : {2, 1, 1, 1}) Append(matrix, length, 4);
  for (const uint64_t column : {0, 1, 1, 1, 1}) Append(matrix, column, 4);
  for (const double p : {0.25, 0.75, 1.0, 1.0, 1.0}) AppendDouble(matrix, p);
  Files files = Write(testing::StorageExample());
  files.matrix = matrix;
  const Mdp mdp =
      ParsePetscMdp(files.sidecar, files.matrix, files.rewards, "m.petsc").mdp;
  EXPECT_EQ(mdp.num_entries(), 3);
  EXPECT_TRUE(mdp.is_terminal(1));
  files.matrix.replace(48, 4, std::string("\0\0\0\0", 4));  // row 3's column
  EXPECT_EQ(ErrorOf(files),
            "m.petsc.P: row 3: state 1 is terminal (the sidecar says) but "
            "moves to state 0 (byte 48)");
}

TEST(PetscBinary, RefusesBadFiles) {
  const Files good = Write(testing::StorageExample());
  Files bad = good;
  bad.matrix = good.rewards;
  EXPECT_EQ(ErrorOf(bad),
            "m.petsc.P: not a PETSc binary matrix: its class id is 1211214 "
            "(a vector's), not 1211216 (MAT_FILE_CLASSID)");
  bad = good;
  bad.matrix.resize(30);
  EXPECT_EQ(ErrorOf(bad),
            "m.petsc.P: truncated: the file ends at byte 30, inside the row "
            "lengths (bytes 16 to 32)");
  bad = good;
  bad.matrix += "x";
  EXPECT_EQ(ErrorOf(bad),
            "m.petsc.P: 1 bytes after the end of its data at byte 68: one "
            "object a file");
  bad = good;
  bad.matrix[19] = 9;  // row 0's length
  EXPECT_EQ(ErrorOf(bad),
            "m.petsc.P: row 0 has length 9, not in [0, 2] (byte 16)");
  bad = good;
  bad.matrix[15] = 100;  // nonzeros
  EXPECT_EQ(ErrorOf(bad),
            "m.petsc.P: truncated: the file ends at byte 68, inside the column "
            "indices (bytes 32 to 432)");
  bad = good;
  bad.matrix[35] = 5;  // the first column
  EXPECT_EQ(ErrorOf(bad),
            "m.petsc.P: row 0 (state 0, action 0): column 5 out of range [0, "
            "2) (byte 32)");
  bad = good;
  bad.matrix[7] = 6;  // rows
  EXPECT_EQ(ErrorOf(bad),
            "m.petsc.P: a 6 x 2 matrix, but the sidecar's 2 states and 2 "
            "actions need 4 x 2 (row s*A + a is P(.|s,a))");
  bad = good;
  bad.rewards.resize(20);
  EXPECT_EQ(ErrorOf(bad),
            "m.petsc.r: truncated: the file ends at byte 20, inside the "
            "values (bytes 8 to 40)");
  bad = good;
  bad.rewards.replace(32, 8, std::string("\x3f\xf0\0\0\0\0\0\0", 8));
  EXPECT_EQ(ErrorOf(bad),
            "m.petsc.r: entry 3: state 1 is terminal, but its reward for "
            "action 1 is 1, not 0");
  bad = good;
  bad.sidecar.replace(bad.sidecar.find("\"version\""), 9, "\"versions\"");
  EXPECT_EQ(ErrorOf(bad), "m.petsc: unknown key \"versions\"");
  bad = good;
  bad.sidecar.replace(bad.sidecar.find("[1]"), 3, "[2]");
  EXPECT_EQ(ErrorOf(bad),
            "m.petsc: terminal[0] must be a state index in [0, 2)");
  bad = good;
  bad.matrix.replace(44, 8, std::string("\x3f\xe0\0\0\0\0\0\0", 8));
  EXPECT_THROW(ParsePetscMdp(bad.sidecar, bad.matrix, bad.rewards, "m.petsc"),
               ProbabilitySumError);
  EXPECT_THAT(ErrorOf(bad), HasSubstr("probabilities sum to 1.25"));
}

TEST(PetscBinary, TheSidecarIsAStemDotPetsc) {
  const PetscPaths paths = PetscPathsOf("out/lake.PETSC");
  EXPECT_EQ(paths.matrix, "out/lake.P");
  EXPECT_EQ(paths.rewards, "out/lake.r");
  EXPECT_THROW(PetscPathsOf("lake.json"), InvalidInput);
  EXPECT_THROW(PetscPathsOf("out/.petsc"), InvalidInput);
}

}  // namespace
}  // namespace bellman
