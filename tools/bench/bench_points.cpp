// Undistortion of detected pixels (camproj_undistort_pixels against cv::undistortPoints),
// run by `camproj bench projection` for each cloud size.
#include <camproj/camproj.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "harness.h"
#include "scene.h"

// Undistortion of pixels to normalised points: camproj_undistort_pixels with its default
// criteria (converged to 1e-10 px) against cv::undistortPoints with its default criteria
// (5 fixed-point iterations, which leave up to ~1e-3 px near this lens's corners).
void bench_undistort_points(const Scene &sc, camproj_context *cpu, size_t n, bool use_float,
                            int repeats, Report &report)
{
    const camproj_scalar_type type = use_float ? CAMPROJ_SCALAR_FLOAT32 : CAMPROJ_SCALAR_FLOAT64;
    const size_t scalar = use_float ? sizeof(float) : sizeof(double);
    cv::Mat px = make_pixels(n, use_float);
    cv::Mat cvK(3, 3, CV_64F, const_cast<double *>(sc.K)),
        cvD(5, 1, CV_64F, const_cast<double *>(sc.D));
    std::vector<unsigned char> out(2 * scalar * n), status(n);
    camproj_input_view in = camproj_input_packed(px.data, n, 2, type);
    camproj_undistort_outputs outputs = {
        camproj_output_packed(out.data(), n, 2, type),
        camproj_output_packed(status.data(), n, 1, CAMPROJ_SCALAR_UINT8)};
    camproj_point_counts counts{};
    double t_cpu = median_ms(repeats, [&] {
        check(camproj_undistort_pixels(cpu, &sc.cam, &in, nullptr, &outputs, &counts), "undistort");
    });
    cv::Mat cv_out;
    double t_cv = median_ms(repeats, [&] { cv::undistortPoints(px, cv_out, cvK, cvD); });
    double mp = static_cast<double>(n) / 1e6;
    const std::string bench_case = "undistortion " + std::to_string(n) + " points";
    report.note("%zu distorted pixels to normalised points:\n", n);
    report.result(bench_case, "cv::undistortPoints (5 iterations)", t_cv, mp / (t_cv / 1e3),
                  "Mpts/s");
    char comment[96];
    std::snprintf(comment, sizeof comment, "%.2fx OpenCV, %zu of %zu converged", t_cv / t_cpu,
                  counts.counts[CAMPROJ_POINT_OK], n);
    report.result(bench_case, "camproj cpu (converged, 1e-10 px)", t_cpu, mp / (t_cpu / 1e3),
                  "Mpts/s", comment);
    // The two agree up to OpenCV's unconverged iterations (in pixels through fx).
    double diff = 0;
    for (size_t i = 0; i < n; i += 97) {
        if (status[i] != CAMPROJ_POINT_OK)
            continue;
        double cx = use_float ? cv_out.at<cv::Vec2f>(int(i))[0] : cv_out.at<cv::Vec2d>(int(i))[0];
        double cy = use_float ? cv_out.at<cv::Vec2f>(int(i))[1] : cv_out.at<cv::Vec2d>(int(i))[1];
        diff = std::max(diff, sc.K[0] * std::hypot(value_at(out, 2 * i, use_float) - cx,
                                                   value_at(out, 2 * i + 1, use_float) - cy));
    }
    report.note("  camproj vs cv::undistortPoints on sampled points: max %.3g px (OpenCV stops "
                "after 5 iterations)\n",
                diff);
}
