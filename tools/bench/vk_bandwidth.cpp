#include "vk_bandwidth.h"

#include <algorithm>
#include <vector>

namespace
{

struct Vk {
    PFN_vkGetDeviceProcAddr gdpa;
#define F(name) PFN_##name name;
    F(vkGetPhysicalDeviceMemoryProperties)
    F(vkGetPhysicalDeviceProperties)
    F(vkCreateBuffer)
    F(vkDestroyBuffer) F(vkGetBufferMemoryRequirements) F(vkAllocateMemory) F(vkFreeMemory)
        F(vkBindBufferMemory) F(vkCreateCommandPool) F(vkDestroyCommandPool)
            F(vkAllocateCommandBuffers) F(vkBeginCommandBuffer) F(vkEndCommandBuffer)
                F(vkCmdCopyBuffer) F(vkCmdWriteTimestamp) F(vkCmdResetQueryPool)
                    F(vkCreateQueryPool) F(vkDestroyQueryPool) F(vkGetQueryPoolResults)
                        F(vkQueueSubmit) F(vkQueueWaitIdle) F(vkResetCommandBuffer)
#undef F
};

} // namespace

double measure_copy_bandwidth(const camproj_vulkan_handles &h, size_t bytes)
{
    Vk vk{};
    auto gipa = h.get_instance_proc_addr;
    vk.gdpa = reinterpret_cast<PFN_vkGetDeviceProcAddr>(gipa(h.instance, "vkGetDeviceProcAddr"));
    vk.vkGetPhysicalDeviceMemoryProperties =
        reinterpret_cast<PFN_vkGetPhysicalDeviceMemoryProperties>(
            gipa(h.instance, "vkGetPhysicalDeviceMemoryProperties"));
    vk.vkGetPhysicalDeviceProperties = reinterpret_cast<PFN_vkGetPhysicalDeviceProperties>(
        gipa(h.instance, "vkGetPhysicalDeviceProperties"));
#define D(name) vk.name = reinterpret_cast<PFN_##name>(vk.gdpa(h.device, #name));
    D(vkCreateBuffer)
    D(vkDestroyBuffer) D(vkGetBufferMemoryRequirements) D(vkAllocateMemory) D(vkFreeMemory)
        D(vkBindBufferMemory) D(vkCreateCommandPool) D(vkDestroyCommandPool)
            D(vkAllocateCommandBuffers) D(vkBeginCommandBuffer) D(vkEndCommandBuffer)
                D(vkCmdCopyBuffer) D(vkCmdWriteTimestamp) D(vkCmdResetQueryPool)
                    D(vkCreateQueryPool) D(vkDestroyQueryPool) D(vkGetQueryPoolResults)
                        D(vkQueueSubmit) D(vkQueueWaitIdle) D(vkResetCommandBuffer)
#undef D
                            VkPhysicalDeviceMemoryProperties mem;
    vk.vkGetPhysicalDeviceMemoryProperties(h.physical_device, &mem);
    VkPhysicalDeviceProperties props;
    vk.vkGetPhysicalDeviceProperties(h.physical_device, &props);

    VkBuffer buf[2] = {};
    VkDeviceMemory dm[2] = {};
    for (int i = 0; i < 2; i++) {
        VkBufferCreateInfo bi{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
        bi.size = bytes;
        bi.usage = VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT;
        if (vk.vkCreateBuffer(h.device, &bi, nullptr, &buf[i]) != VK_SUCCESS)
            return -1;
        VkMemoryRequirements req;
        vk.vkGetBufferMemoryRequirements(h.device, buf[i], &req);
        uint32_t type = UINT32_MAX;
        for (uint32_t t = 0; t < mem.memoryTypeCount && type == UINT32_MAX; t++)
            if ((req.memoryTypeBits & (1u << t)) &&
                (mem.memoryTypes[t].propertyFlags & VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT))
                type = t;
        VkMemoryAllocateInfo ai{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
        ai.allocationSize = req.size;
        ai.memoryTypeIndex = type;
        if (type == UINT32_MAX || vk.vkAllocateMemory(h.device, &ai, nullptr, &dm[i]) != VK_SUCCESS)
            return -1;
        vk.vkBindBufferMemory(h.device, buf[i], dm[i], 0);
    }
    VkCommandPoolCreateInfo pi{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
    pi.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
    pi.queueFamilyIndex = h.queue_family;
    VkCommandPool pool;
    vk.vkCreateCommandPool(h.device, &pi, nullptr, &pool);
    VkCommandBufferAllocateInfo ci{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
    ci.commandPool = pool;
    ci.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    ci.commandBufferCount = 1;
    VkCommandBuffer cmd;
    vk.vkAllocateCommandBuffers(h.device, &ci, &cmd);
    VkQueryPoolCreateInfo qi{VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
    qi.queryType = VK_QUERY_TYPE_TIMESTAMP;
    qi.queryCount = 2;
    VkQueryPool qp;
    vk.vkCreateQueryPool(h.device, &qi, nullptr, &qp);

    std::vector<double> seconds;
    for (int rep = 0; rep < 6; rep++) {
        VkCommandBufferBeginInfo b{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
        vk.vkBeginCommandBuffer(cmd, &b);
        vk.vkCmdResetQueryPool(cmd, qp, 0, 2);
        vk.vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, qp, 0);
        VkBufferCopy region{0, 0, bytes};
        vk.vkCmdCopyBuffer(cmd, buf[0], buf[1], 1, &region);
        vk.vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, qp, 1);
        vk.vkEndCommandBuffer(cmd);
        VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
        si.commandBufferCount = 1;
        si.pCommandBuffers = &cmd;
        vk.vkQueueSubmit(h.queue, 1, &si, VK_NULL_HANDLE);
        vk.vkQueueWaitIdle(h.queue);
        uint64_t t[2];
        if (vk.vkGetQueryPoolResults(h.device, qp, 0, 2, sizeof t, t, sizeof t[0],
                                     VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT) ==
                VK_SUCCESS &&
            rep > 0) // the first copy faults the pages in
            seconds.push_back(double(t[1] - t[0]) * props.limits.timestampPeriod * 1e-9);
        vk.vkResetCommandBuffer(cmd, 0);
    }
    vk.vkDestroyQueryPool(h.device, qp, nullptr);
    vk.vkDestroyCommandPool(h.device, pool, nullptr);
    for (int i = 0; i < 2; i++) {
        vk.vkDestroyBuffer(h.device, buf[i], nullptr);
        vk.vkFreeMemory(h.device, dm[i], nullptr);
    }
    if (seconds.empty())
        return -1;
    std::sort(seconds.begin(), seconds.end());
    double s = seconds[seconds.size() / 2];
    return s > 0 ? 2.0 * double(bytes) / s / 1e9 : -1;
}
