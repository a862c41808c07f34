// Context creation: the CPU backend's, and the Vulkan backend's the first time (an empty
// pipeline cache), later (the cache on disk), until a first result, and with the kernels
// compiled on creation. Run by `camproj bench projection`.
#include "bench_contexts.h"

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <unistd.h>

ContextTimes time_context_creation(const camproj_context_options &params,
                                   const camproj_camera &cam, bool want_vulkan,
                                   const Report &report, camproj_context **gpu)
{
    ContextTimes t;
    t.create_cpu = median_ms(5, [&] {
        camproj_context *c = nullptr;
        check(camproj_context_create(&params, &c), "cpu context");
        camproj_context_destroy(c);
    });
    if (want_vulkan) {
        camproj_context_options vp = params;
        vp.backend = CAMPROJ_BACKEND_VULKAN;
        auto create_destroy_with = [&](const camproj_context_options &p) {
            camproj_context *c = nullptr;
            check(camproj_context_create(&p, &c), "vulkan context");
            camproj_context_destroy(c);
        };
        auto create_destroy = [&] { create_destroy_with(vp); };
        // Creation is quick because the kernels compile on the context's own thread; what
        // a caller waits for until its first result, and creation that compiles first
        // (vulkan_compile_on_create), are measured too.
        auto create_project_destroy = [&] {
            camproj_context *c = nullptr;
            check(camproj_context_create(&vp, &c), "vulkan context");
            double xyz[3] = {0.1, 0.2, 3.0}, uv[2];
            camproj_input_view in = camproj_input_packed(xyz, 1, 3, CAMPROJ_SCALAR_FLOAT64);
            camproj_projection_outputs o{};
            o.pixels = camproj_output_packed(uv, 1, 2, CAMPROJ_SCALAR_FLOAT64);
            check(camproj_project_points(c, &cam, &in, &o, nullptr), "first projection");
            camproj_context_destroy(c);
        };
        camproj_context_options eager = vp;
        eager.vulkan_compile_on_create = 1;
        auto create_compiled_destroy = [&] { create_destroy_with(eager); };
        if (camproj_context_create(&vp, gpu) == CAMPROJ_OK) {
            // Creation with the on-disk pipeline cache in a fresh folder: the first context
            // compiles every kernel, the later ones read them back.
            const char *user = std::getenv("CAMPROJ_PIPELINE_CACHE");
            std::string saved = user ? user : "";
            char folder[] = "/tmp/camproj-bench-cache-XXXXXX";
            if (mkdtemp(folder)) {
                setenv("CAMPROJ_PIPELINE_CACHE", folder, 1);
                auto t0 = std::chrono::steady_clock::now();
                create_destroy();
                t.create_cold =
                    std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                        .count();
                t.create_vk = median_ms(5, create_destroy);
                t.first_result = median_ms(5, create_project_destroy);
                t.create_compiled = median_ms(5, create_compiled_destroy);
                std::error_code ec;
                std::filesystem::remove_all(folder, ec);
                if (user)
                    setenv("CAMPROJ_PIPELINE_CACHE", saved.c_str(), 1);
                else
                    unsetenv("CAMPROJ_PIPELINE_CACHE");
            } else {
                t.create_vk = median_ms(5, create_destroy);
            }
        } else {
            report.note("no Vulkan context: %s\n", camproj_last_error_message());
        }
    }
    return t;
}

void report_context_creation(const ContextTimes &t, bool have_gpu, const Report &report)
{
    report.note("context creation: cpu %.3f ms", t.create_cpu);
    if (have_gpu && t.create_cold >= 0)
        report.note(", vulkan %.1f ms the first time (empty pipeline cache), %.1f ms later "
                    "(pipeline cache on disk)",
                    t.create_cold, t.create_vk);
    else if (have_gpu)
        report.note(", vulkan %.1f ms", t.create_vk);
    report.note("\n");
    if (have_gpu && t.create_cold >= 0) {
        report.result("vulkan context creation", "first, empty pipeline cache", t.create_cold,
                      1e3 / t.create_cold, "contexts/s");
        report.result("vulkan context creation", "later, pipeline cache on disk", t.create_vk,
                      1e3 / t.create_vk, "contexts/s");
        report.result("vulkan context creation", "later, then a first projection", t.first_result,
                      1e3 / t.first_result, "contexts/s");
        report.result("vulkan context creation", "later, kernels compiled on creation",
                      t.create_compiled, 1e3 / t.create_compiled, "contexts/s");
    }
}
