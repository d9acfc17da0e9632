// CpuFeatures: oneDNN's ISA names cap what lcpr uses, unknown names cap nothing (as in oneDNN), and
// this process's features are the hardware's capped by its environment.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <iostream>
#include <string>

#include "core/CpuFeatures.hpp"

namespace lcpr {
namespace {

CpuFeatures everything() {
  CpuFeatures f;
  f.avx2 = f.avx512 = f.avx512_bf16 = true;
  f.model = "Test CPU";
  return f;
}

TEST(CpuFeatures, OneDnnIsaNamesCapWhatLcprUses) {
  struct Case {
    const char* isa;
    bool avx2, avx512, bf16;
  };
  for (const Case& c : {Case{"SSE41", false, false, false}, Case{"AVX", false, false, false},
                        Case{"AVX2", true, false, false}, Case{"avx2", true, false, false},
                        Case{"AVX2_VNNI", true, false, false}, Case{"AVX512_MIC", true, false, false},
                        Case{"AVX512_CORE", true, true, false}, Case{"Avx512_Core_Vnni", true, true, false},
                        Case{"AVX512_CORE_BF16", true, true, true}, Case{"AVX512_CORE_AMX", true, true, true},
                        Case{"ALL", true, true, true}}) {
    const CpuFeatures f = everything().cappedAt(c.isa, "ONEDNN_MAX_CPU_ISA");
    EXPECT_EQ(f.avx2, c.avx2) << c.isa;
    EXPECT_EQ(f.avx512, c.avx512) << c.isa;
    EXPECT_EQ(f.avx512_bf16, c.bf16) << c.isa;
    const bool lowered = !(c.avx2 && c.avx512 && c.bf16);
    EXPECT_EQ(f.cap, lowered ? std::string("ONEDNN_MAX_CPU_ISA=") + c.isa : "") << c.isa;
    EXPECT_EQ(f.identity(),
              lowered ? std::string("Test CPU [ONEDNN_MAX_CPU_ISA=") + c.isa + "]" : "Test CPU");
  }
  const CpuFeatures capped = everything().cappedAt("AVX2", "DNNL_MAX_CPU_ISA");
  EXPECT_EQ(capped.describe(), "Test CPU (AVX2+FMA); capped by DNNL_MAX_CPU_ISA=AVX2");
  EXPECT_EQ(capped.capNote(), " (DNNL_MAX_CPU_ISA=AVX2 caps what lcpr and oneDNN use)");
  EXPECT_EQ(everything().describe(), "Test CPU (AVX2+FMA, AVX-512, AVX512_BF16)");
  EXPECT_EQ(everything().capNote(), "");
  // CPUs of one model name are told apart by their CPUID family and model.
  CpuFeatures zen3 = everything(), zen5 = everything();
  zen3.model = zen5.model = "AMD EPYC";
  zen3.family = 25;
  zen5.family = 26;
  zen3.model_number = 1;
  zen5.model_number = 2;
  EXPECT_EQ(zen3.identity(), "AMD EPYC, family 25 model 1");
  EXPECT_EQ(zen5.cappedAt("AVX2", "ONEDNN_MAX_CPU_ISA").identity(),
            "AMD EPYC, family 26 model 2 [ONEDNN_MAX_CPU_ISA=AVX2]");
}

TEST(CpuFeatures, UnknownNamesAndCapsAboveTheHardwareChangeNothing) {
  for (const char* isa : {"AVX-2", "", "avx512", "AVX2 "}) {
    const CpuFeatures f = everything().cappedAt(isa, "ONEDNN_MAX_CPU_ISA");
    EXPECT_TRUE(f.avx2 && f.avx512 && f.avx512_bf16) << isa;
    EXPECT_EQ(f.cap, "") << isa;
  }
  CpuFeatures zen3 = everything();
  zen3.avx512 = zen3.avx512_bf16 = false;
  const CpuFeatures f = zen3.cappedAt("AVX2", "ONEDNN_MAX_CPU_ISA");
  EXPECT_TRUE(f.avx2);
  EXPECT_EQ(f.cap, "") << "a cap that removes nothing is not reported";
  EXPECT_EQ(f.describe(), "Test CPU (AVX2+FMA)");
  CpuFeatures old;
  old.model = "Old";
  EXPECT_EQ(old.describe(), "Old (no AVX2)");
}

TEST(CpuFeatures, ThisProcessSeesTheHardwareCappedByItsEnvironment) {
  const CpuFeatures hardware = CpuFeatures::detect();
  const CpuFeatures& here = CpuFeatures::current();
  std::cout << "hardware: " << hardware.describe() << "\nthis process: " << here.describe() << "\n";
  EXPECT_FALSE(hardware.model.empty());
  EXPECT_TRUE(!hardware.avx512_bf16 || hardware.avx512);
  // The family and model are the kernel's (/proc/cpuinfo "cpu family" and "model").
  std::ifstream cpuinfo("/proc/cpuinfo");
  int family = -1, model = -1;
  for (std::string line; std::getline(cpuinfo, line) && (family < 0 || model < 0);) {
    const auto colon = line.find(':');
    if (colon == std::string::npos) continue;
    const std::string key = line.substr(0, line.find_last_not_of(" \t", colon - 1) + 1);
    if (key == "cpu family") family = std::stoi(line.substr(colon + 1));
    if (key == "model") model = std::stoi(line.substr(colon + 1));
  }
  std::cout << "identity: " << hardware.identity() << "\n";
  EXPECT_EQ(hardware.family, family);
  EXPECT_EQ(hardware.model_number, model);
  const char* onednn = std::getenv("ONEDNN_MAX_CPU_ISA");
  const char* dnnl = std::getenv("DNNL_MAX_CPU_ISA");
  if (onednn && *onednn) {
    EXPECT_EQ(here.describe(), hardware.cappedAt(onednn, "ONEDNN_MAX_CPU_ISA").describe());
  } else if (dnnl && *dnnl) {
    EXPECT_EQ(here.describe(), hardware.cappedAt(dnnl, "DNNL_MAX_CPU_ISA").describe());
  } else {
    EXPECT_EQ(here.describe(), hardware.describe());
    EXPECT_EQ(here.cap, "");
  }
  // The suite's AVX2 entries (<suite>.OnAVX2) run as on an AVX2-only CPU whatever this one has.
  if (onednn && std::string(onednn) == "AVX2") {
    EXPECT_FALSE(here.avx512);
    EXPECT_FALSE(here.avx512_bf16);
    EXPECT_EQ(here.avx2, hardware.avx2);
  }
}

}  // namespace
}  // namespace lcpr
