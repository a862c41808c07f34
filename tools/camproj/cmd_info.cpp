// camproj info: what this build and machine offer.
#include <camproj/camproj.h>

#include <algorithm>
#include <cstdio>
#include <vector>

#include "cli.h"
#include "commands.h"

namespace
{

const char *kUsage =
    "usage: camproj info\n\n"
    "Prints camproj's version, the backends compiled in, the Vulkan devices with the\n"
    "limits camproj plans its work by, and the backend `--backend auto` chooses.\n";

double mib(uint64_t bytes)
{
    return double(bytes) / double(1 << 20);
}

} // namespace

int cmd_info(int argc, char **argv)
{
    cli::Args args(argc, argv, {});
    if (args.help()) {
        std::fputs(kUsage, stdout);
        return cli::kExitOk;
    }
    if (!args.positional().empty())
        throw cli::UsageError("takes no arguments (see --help)");
    std::printf("camproj %s\n", camproj_version_string());
    size_t count = 0;
    // One enumeration (each creates a Vulkan instance) unless there are more than 16.
    std::vector<camproj_device_desc> devices(16);
    camproj_status listed = camproj_list_devices(devices.data(), devices.size(), &count);
    if (listed == CAMPROJ_OK && count > devices.size()) {
        devices.resize(count);
        listed = camproj_list_devices(devices.data(), devices.size(), &count);
    }
    devices.resize(std::min(count, devices.size()));
    bool vulkan_built = listed != CAMPROJ_ERROR_UNSUPPORTED;
    std::printf("backends compiled in: cpu%s\n", vulkan_built ? ", vulkan" : "");
    {
        cli::Context cpu = cli::make_context(CAMPROJ_BACKEND_CPU);
        camproj_context_info info{};
        camproj_context_get_info(cpu.get(), &info);
        std::printf("cpu backend: %u threads, vectorised loops: %s\n",
                    camproj_context_num_threads(cpu.get()), info.cpu_simd);
    }
    if (vulkan_built) {
        if (listed != CAMPROJ_OK) {
            std::printf("vulkan devices: none (%s)\n", camproj_last_error_message());
        } else {
            std::printf("vulkan devices: %zu\n", count);
            for (size_t i = 0; i < devices.size(); i++) {
                const camproj_device_desc &d = devices[i];
                std::printf("  [%zu] %s (%s), Vulkan %u.%u.%u, vendor 0x%04x device 0x%04x\n", i,
                            d.name, camproj_device_type_name(d.type), d.vulkan_api_version >> 22,
                            (d.vulkan_api_version >> 12) & 0x3ff, d.vulkan_api_version & 0xfff,
                            d.vendor_id, d.device_id);
                if (!d.usable) {
                    std::printf("      not usable by camproj: %s\n", d.unusable_reason);
                    continue;
                }
                std::printf(
                    "      subgroup size %u, workgroup invocations <= %u, workgroups x <= %u\n",
                    d.subgroup_size, d.max_workgroup_invocations, d.max_workgroup_count_x);
                std::printf(
                    "      storage buffer range %.0f MiB, allocation %.0f MiB, device-local heap "
                    "%.0f MiB, 2D images <= %u px\n",
                    mib(d.max_storage_buffer_range), mib(d.max_memory_allocation),
                    mib(d.device_local_bytes), d.max_image_dimension_2d);
            }
        }
    }
    camproj_context_options p = camproj_context_options_default();
    camproj_context *ctx = nullptr;
    cli::check(camproj_context_create(&p, &ctx), "creating the auto context");
    cli::Context automatic(ctx);
    std::printf("auto chooses: %s (%s)\n", camproj_backend_name(camproj_context_backend(ctx)),
                camproj_context_device_name(ctx));
    return cli::kExitOk;
}
