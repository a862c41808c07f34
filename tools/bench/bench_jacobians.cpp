// Projection with its Jacobian against cv::projectPoints asked for its Jacobian, run by
// `camproj bench projection` on its first cloud.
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

// Projection with its Jacobian in cv::projectPoints' layout (2N x 15 for the scene's 5
// coefficients), against cv::projectPoints asked for its Jacobian; the points as given.
void bench_jacobians(const Scene &sc, camproj_context *cpu, const cv::Mat &pts, size_t n,
                     bool use_float, int repeats, Report &report)
{
    const camproj_scalar_type type = use_float ? CAMPROJ_SCALAR_FLOAT32 : CAMPROJ_SCALAR_FLOAT64;
    cv::Mat cvK(3, 3, CV_64F, const_cast<double *>(sc.K)),
        cvD(5, 1, CV_64F, const_cast<double *>(sc.D)),
        rvec(3, 1, CV_64F, const_cast<double *>(sc.rvec)),
        tvec(3, 1, CV_64F, const_cast<double *>(sc.tvec));
    cv::Mat img, jac;
    double t_cv = median_ms(repeats, [&] { cv::projectPoints(pts, rvec, tvec, cvK, cvD, img, jac); });
    std::vector<double> ours(2 * n * 15);
    std::vector<unsigned char> status(n);
    camproj_input_view in = camproj_input_packed(pts.data, n, 3, type);
    camproj_output_view st = camproj_output_packed(status.data(), n, 1, CAMPROJ_SCALAR_UINT8);
    double t_cpu = median_ms(repeats, [&] {
        check(camproj_project_jacobian_opencv(cpu, &sc.cam, nullptr, &in, ours.data(), ours.size(), &st,
                                              nullptr),
              "jacobian");
    });
    double worst = 0;
    for (size_t r = 0; r < 2 * n; r += 193) {
        if (status[r / 2] != CAMPROJ_POINT_OK)
            continue;
        for (int c = 0; c < 15; c++) {
            const double b = jac.at<double>(int(r), c);
            worst = std::max(worst, std::abs(ours[r * 15 + size_t(c)] - b) / std::max(std::abs(b), 1e-9));
        }
    }
    const double mp = double(n) / 1e6;
    const std::string bench_case = "jacobian " + std::to_string(n) + " points";
    report.note("%zu points projected with their Jacobian (cv::projectPoints' layout, 2N x 15):\n", n);
    report.result(bench_case, "cv::projectPoints with its Jacobian", t_cv, mp / (t_cv / 1e3), "Mpts/s");
    report.result(bench_case, "camproj project_jacobian_opencv, cpu", t_cpu, mp / (t_cpu / 1e3),
                  "Mpts/s", fmt("%.2fx OpenCV; sampled entries within %.2g relative", t_cv / t_cpu, worst));
}
