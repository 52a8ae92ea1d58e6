// Tests parameterised over every Highway target this build compiled and this CPU runs:
// TEST_P(SuiteName, ...) on a fixture derived from PerTarget, instantiated with
//   INSTANTIATE_TEST_SUITE_P(Targets, SuiteName, ::testing::ValuesIn(simd::availableTargets()),
//                            targetTestName);
// so that test names carry the target (Targets/SuiteName.Test/AVX2).
#pragma once

#include <gtest/gtest.h>

#include <cctype>
#include <cstdint>
#include <string>

#include "tessera/simd/dispatch.h"

class PerTarget : public ::testing::TestWithParam<int64_t> {
 protected:
  const tessera::simd::Kernels* k() const { return tessera::simd::kernelsFor(GetParam()); }
};

inline std::string targetTestName(const ::testing::TestParamInfo<int64_t>& info) {
  std::string s = tessera::simd::targetName(info.param);
  for (char& c : s)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  return s;
}
