// PyTorch is the real client of the checkpoints t4t writes: Debian's python3-torch loads them with
// torch.load (also with weights_only=True) and every tensor is checked against the reference file
// PyTorch wrote (tests/checkpoint/torch_load_check.py).
#include <gtest/gtest.h>

#include <string>

#include "test_util.h"

namespace t4t {
namespace {

std::string t4t_bin() { return (build_dir() / "t4t").string(); }
std::string checker() { return (source_dir() / "tests" / "checkpoint" / "torch_load_check.py").string(); }

void require_python_torch() {
  std::string out;
  ASSERT_EQ(run_command("/usr/bin/python3 -c 'import torch'", &out), 0)
      << "python3-torch is needed (scripts/install_deps.sh installs it): " << out;
}

TEST(TorchLoad, PyTorchReadsEveryTensorWeWrote) {
  require_python_torch();
  TempDir tmp;
  const std::string ref = (reference_dir() / "pvt_tiny_dual_e64_c12_c13.pth").string();
  const std::string ours = (tmp.path() / "ours.pth").string(), half = (tmp.path() / "ours16.pth").string();
  std::string out;
  ASSERT_EQ(run_command(t4t_bin() + " convert --checkpoint " + ref + " --out " + ours, &out), 0) << out;
  ASSERT_EQ(run_command(t4t_bin() + " convert --checkpoint " + ref + " --out " + half +
                            " --dtype float16 --state-dict-only",
                        &out),
            0)
      << out;
  ASSERT_EQ(run_command("/usr/bin/python3 " + checker() + " " + ref + " " + ours, &out), 0) << out;
  EXPECT_NE(out.find("\"problems\": []"), std::string::npos) << out;
  ASSERT_EQ(run_command("/usr/bin/python3 " + checker() + " " + ref + " " + half + " --half", &out), 0) << out;

  // the checker fails where it should: float16 weights are not the float32 ones
  EXPECT_NE(run_command("/usr/bin/python3 " + checker() + " " + ref + " " + half, &out), 0) << out;
}

TEST(TorchLoad, PyTorchReadsTheShippedModelAndAnAverage) {
  require_python_torch();
  TempDir tmp;
  const std::string ref = (reference_dir() / "pvtv2_b1_single_e64_c19.pth").string();
  const std::string avg = (tmp.path() / "avg.pth").string();
  std::string out;
  // the mean of a checkpoint with itself is the checkpoint (averaged in float64, written as float32)
  ASSERT_EQ(run_command(t4t_bin() + " convert --checkpoint " + ref + " --average " + ref + " --out " + avg, &out), 0)
      << out;
  ASSERT_EQ(run_command("/usr/bin/python3 " + checker() + " " + ref + " " + avg, &out), 0) << out;
  // the shipped demo model (written by t4t convert --dtype float16 --state-dict-only)
  const std::string demo = (source_dir() / "models" / "demo" / "t4t_demo.pth").string();
  ASSERT_EQ(run_command("/usr/bin/python3 -c \"import torch; sd = torch.load('" + demo +
                            "', map_location='cpu', weights_only=True); "
                            "assert all(v.dtype == torch.float16 for v in sd.values() if v.is_floating_point()); "
                            "print(len(sd))\"",
                        &out),
            0)
      << out;
  EXPECT_GT(std::stoi(out), 100) << out;
}

}  // namespace
}  // namespace t4t
