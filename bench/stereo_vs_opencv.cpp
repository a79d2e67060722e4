// ftsim's JPL stereo pipeline against OpenCV StereoBM on real Middlebury data.
//
//   stereo_vs_opencv [--json] [--reps N]    speed (Aloe)
//   stereo_vs_opencv --accuracy [--json]    accuracy (Tsukuba, Cones)
//   common: [--simd LEVEL] [--prefilter dog|x-gradient] [--uniqueness PCT] [--max-cost C]
//
// ftsim runs with the library defaults (stereo_params.h: DoG prefilter, 7×7
// window, peak + L/R + blob filters) unless the common options change them.
//
// Speed: for each case both run single-threaded (cv::setNumThreads(1)) and
// interleaved in the same process (alternating which goes first), after two
// warm-up runs each; the table shows the median of N ≥ 15 repetitions. ftsim
// runs prefilter → correlator → peak + L/R + blob filters → subpixel (no
// models: no rectification, no triangulation); StereoBM runs with a 7×7
// window, its prefilter, uniqueness 15, texture 10, disp12MaxDiff 1 and
// speckle window 100 / range 16 (1 px).
//
// Accuracy: density = valid pixels / pixels with known truth, and the bad rate
// = share of valid pixels more than 1 px from the truth, both over the pixels
// with known truth right of the band where the whole range cannot be
// searched (x < ndisp − 1 + window/2), as data/README.md says.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <memory>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "ftsim/base/json.h"
#include "ftsim/vision/stereo.h"

namespace {

using ftsim::JsonLine;
using namespace ftsim::vision;
using Clock = std::chrono::steady_clock;

const std::string kData = FTSIM_SOURCE_DIR "/data/middlebury/";
constexpr int kWindow = 7;

cv::Mat readGrey(const std::string& path) {
  cv::Mat m = cv::imread(path, cv::IMREAD_GRAYSCALE);
  if (m.empty()) throw std::runtime_error("cannot read " + path);
  return m;
}

cv::Ptr<cv::StereoBM> makeStereoBM(int ndisp) {
  cv::Ptr<cv::StereoBM> bm = cv::StereoBM::create(ndisp, kWindow);
  bm->setUniquenessRatio(15);
  bm->setTextureThreshold(10);
  bm->setDisp12MaxDiff(1);
  bm->setSpeckleWindowSize(100);
  bm->setSpeckleRange(16);
  return bm;
}

/// ftsim's parameters for every case: defaults plus the command-line changes.
StereoParams g_params;

std::unique_ptr<StereoPipeline> makeFtsim(int ndisp) {
  StereoParams p = g_params;
  p.ndisp = ndisp;
  p.window = kWindow;
  return StereoPipeline::create(p);
}

std::string describe(const StereoParams& p) {
  std::string s = p.prefilter == Prefilter::kDog
                      ? "DoG " + std::to_string(p.dog_inner) + "/" + std::to_string(p.dog_outer)
                      : std::string("x-gradient");
  s += ", cap " + std::to_string(p.prefilter_cap);
  if (p.uniqueness) s += ", uniqueness " + std::to_string(p.uniqueness) + "%";
  if (p.max_cost) s += ", max-cost " + std::to_string(p.max_cost);
  return s + ", SIMD " + std::string(toString(resolveSimdLevel(p.simd)));
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(std::lround(q * (v.size() - 1)))];
}

template <class F>
double timeMs(F&& f) {
  const Clock::time_point t0 = Clock::now();
  f();
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

struct SpeedCase {
  std::string name;
  cv::Size size;
  int ndisp;
  const char* note;
};

int runSpeed(bool json, int reps) {
  const cv::Mat full_l = readGrey(kData + "aloe/aloeL.jpg");
  const cv::Mat full_r = readGrey(kData + "aloe/aloeR.jpg");
  const std::vector<SpeedCase> cases = {
      {"aloe_512x512_64", {512, 512}, 64, ""},
      {"aloe_256x240_32", {256, 240}, 32, "paper: ~50 ms (20 fps, Pentium III 750, 8x8 window)"},
      {"aloe_1282x1110_128", full_l.size(), 128, ""},
  };
  if (!json)
    std::printf("stereo_vs_opencv: %d reps, median [p10-p90] ms, single-threaded; ftsim: %s\n",
                reps, describe(g_params).c_str());
  if (!json)
    std::printf("%-20s %24s %24s %7s  %s\n", "case", "ftsim ms", "StereoBM ms", "ratio", "");
  for (const SpeedCase& c : cases) {
    cv::Mat l = full_l, r = full_r;
    if (c.size != full_l.size()) {
      cv::resize(full_l, l, c.size, 0, 0, cv::INTER_AREA);
      cv::resize(full_r, r, c.size, 0, 0, cv::INTER_AREA);
    }
    auto ftsim = makeFtsim(c.ndisp);
    auto bm = makeStereoBM(c.ndisp);
    cv::Mat bm_disp;
    auto run_ftsim = [&] { (void)ftsim->run(l, r); };
    auto run_bm = [&] { bm->compute(l, r, bm_disp); };
    for (int i = 0; i < 2; ++i) {
      run_ftsim();
      run_bm();
    }
    std::vector<double> tf, tb;
    for (int i = 0; i < reps; ++i) {
      if (i % 2 == 0) {
        tf.push_back(timeMs(run_ftsim));
        tb.push_back(timeMs(run_bm));
      } else {
        tb.push_back(timeMs(run_bm));
        tf.push_back(timeMs(run_ftsim));
      }
    }
    const double mf = median(tf), mb = median(tb);
    if (json) {
      std::cout << JsonLine()
                       .add("case", c.name)
                       .add("ftsim_ms", mf)
                       .add("opencv_ms", mb)
                       .add("ratio", mf / mb)
                << "\n";
    } else {
      char f[64], b[64];
      std::snprintf(f, sizeof f, "%.2f [%.2f-%.2f]", mf, quantile(tf, 0.1), quantile(tf, 0.9));
      std::snprintf(b, sizeof b, "%.2f [%.2f-%.2f]", mb, quantile(tb, 0.1), quantile(tb, 0.9));
      std::printf("%-20s %24s %24s %7.3f  %s\n", c.name.c_str(), f, b, mf / mb, c.note);
    }
  }
  return 0;
}

struct Score {
  double density = 0;  ///< [%]
  double bad1 = 0;     ///< [%]
};

// `disp` in px (NaN = invalid), `truth` in px (0 = unknown).
Score score(const cv::Mat& disp, const cv::Mat& truth, int ndisp) {
  const int band = ndisp - 1 + kWindow / 2;
  long known = 0, valid = 0, bad = 0;
  for (int y = 0; y < truth.rows; ++y)
    for (int x = band; x < truth.cols; ++x) {
      const float t = truth.at<float>(y, x);
      if (!(t > 0)) continue;
      ++known;
      const float d = disp.at<float>(y, x);
      if (std::isnan(d)) continue;
      ++valid;
      if (std::abs(d - t) > 1.0f) ++bad;
    }
  return {100.0 * valid / std::max(1L, known), 100.0 * bad / std::max(1L, valid)};
}

int runAccuracy(bool json) {
  struct Scene {
    std::string name, left, right, truth;
    int ndisp;
    double truth_scale;
  };
  const std::vector<Scene> scenes = {
      {"tsukuba", "tsukuba/scene1.row3.col3.ppm", "tsukuba/scene1.row3.col4.ppm",
       "tsukuba/truedisp.row3.col3.pgm", 16, 16.0},
      {"cones", "cones/im2.png", "cones/im6.png", "cones/disp2.pgm", 64, 4.0},
  };
  if (!json) {
    std::printf("stereo_vs_opencv --accuracy; ftsim: %s\n", describe(g_params).c_str());
    std::printf("%-8s %14s %12s %17s %15s\n", "scene", "ftsim density", "ftsim bad1",
                "StereoBM density", "StereoBM bad1");
  }
  for (const Scene& s : scenes) {
    const cv::Mat l = readGrey(kData + s.left), r = readGrey(kData + s.right);
    cv::Mat truth;
    readGrey(kData + s.truth).convertTo(truth, CV_32F, 1.0 / s.truth_scale);
    const StereoResult res = makeFtsim(s.ndisp)->run(l, r);
    cv::Mat fd(res.disparity.size(), CV_32F);
    for (int y = 0; y < fd.rows; ++y)
      for (int x = 0; x < fd.cols; ++x)
        fd.at<float>(y, x) = disparityPixels(res.disparity.at<std::int16_t>(y, x));
    cv::Mat bm16, bd(l.size(), CV_32F);
    makeStereoBM(s.ndisp)->compute(l, r, bm16);
    for (int y = 0; y < bd.rows; ++y)
      for (int x = 0; x < bd.cols; ++x) {
        const short v = bm16.at<short>(y, x);
        bd.at<float>(y, x) = v < 0 ? NAN : v / 16.0f;
      }
    const Score f = score(fd, truth, s.ndisp), b = score(bd, truth, s.ndisp);
    if (json) {
      std::cout << JsonLine()
                       .add("scene", s.name)
                       .add("ftsim_density", f.density)
                       .add("ftsim_bad1", f.bad1)
                       .add("opencv_density", b.density)
                       .add("opencv_bad1", b.bad1)
                << "\n";
    } else {
      std::printf("%-8s %13.1f%% %11.2f%% %16.1f%% %14.2f%%\n", s.name.c_str(), f.density, f.bad1,
                  b.density, b.bad1);
    }
  }
  return 0;
}

template <class E>
E parseEnum(const char* option, const std::string& s) {
  std::string choices;
  for (const auto& n : enumNames(E{})) {
    if (n.name == s) return n.value;
    choices += (choices.empty() ? "" : ", ") + std::string(n.name);
  }
  throw std::runtime_error(std::string(option) + " '" + s + "': expected one of " + choices);
}

int parseInt(const char* option, const char* text, int lo, int hi) {
  char* end = nullptr;
  const long v = std::strtol(text, &end, 10);
  if (*text == '\0' || *end != '\0' || v < lo || v > hi)
    throw std::runtime_error(std::string(option) + " '" + text + "': expected an integer in [" +
                             std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return static_cast<int>(v);
}

}  // namespace

int main(int argc, char** argv) {
  bool json = false, accuracy = false;
  int reps = 21;
  try {
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      if (a == "--json") {
        json = true;
      } else if (a == "--accuracy") {
        accuracy = true;
      } else if (a == "--reps" && i + 1 < argc) {
        reps = parseInt("--reps", argv[++i], 15, 100000);
      } else if (a == "--simd" && i + 1 < argc) {
        g_params.simd = parseEnum<SimdLevel>("--simd", argv[++i]);
      } else if (a == "--prefilter" && i + 1 < argc) {
        g_params.prefilter = parseEnum<Prefilter>("--prefilter", argv[++i]);
      } else if (a == "--uniqueness" && i + 1 < argc) {
        g_params.uniqueness = parseInt("--uniqueness", argv[++i], 0, 100);
      } else if (a == "--max-cost" && i + 1 < argc) {
        g_params.max_cost = parseInt("--max-cost", argv[++i], 0, 254);
      } else {
        std::fprintf(stderr,
                     "usage: stereo_vs_opencv [--json] [--accuracy] [--reps N>=15] "
                     "[--simd auto|scalar|sse2|avx2|avx512] [--prefilter dog|x-gradient] "
                     "[--uniqueness PCT] [--max-cost C]\n");
        return 2;
      }
    }
    cv::setNumThreads(1);
    return accuracy ? runAccuracy(json) : runSpeed(json, reps);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "stereo_vs_opencv: %s\n", e.what());
    return 1;
  }
}
