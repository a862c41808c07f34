// The depth kernels' body (depth64.comp, depth32.comp): project each point, give it its
// status as camproj_render_depth does on the host (src/api/depth.c), its footprint clipped
// to the image and to the bound band of rows, and hand each pixel of it to cp_zb_write,
// which the including kernel defines. Include after kernel_io.glsl.

// The depth's float32 bits in an unsigned order (negative depths below positive ones): the
// key's upper half, as cp_zbuffer_key in src/core/zbuffer.h, its C twin.
uint cp_zb_order(float depth)
{
    uint b = floatBitsToUint(depth);
    return (b & 0x80000000u) != 0u ? ~b : (b | 0x80000000u);
}

void main()
{
    cp_counts_begin();
    cp_camera cam = cp_load_camera();
    float r = float(pc.zb_radius);
    for (uint j = 0u; j < CP_BATCH; j++) {
        uint i = cp_element(j);
        if (i >= pc.count)
            continue;
        cp_vec3 w = cp_v3(cp_load_in0(i, 0u), cp_load_in0(i, 1u), cp_load_in0(i, 2u));
        cp_projection p = cp_project(cam, w);
        uint status = p.status;
        if (status == CP_STATUS_OK) {
            float fu = floor(p.u + 0.5), fv = floor(p.v + 0.5);
            if (!(fu + r >= 0.0 && fu - r < float(pc.zb_width) && fv + r >= 0.0 &&
                  fv - r < float(pc.zb_height))) {
                status = CP_STATUS_OUTSIDE_IMAGE;
            } else {
                float d = p.depth;
                if ((pc.zb_mode & CP_ZB_RANGE) != 0u) {
                    cp_vec3 q = cp_world_to_camera(cam, w);
                    d = sqrt(q.x * q.x + q.y * q.y + q.z * q.z);
                }
                if (isnan(d) || isinf(d)) {
                    status = CP_STATUS_NONFINITE;
                } else if (d >= pc.zb_min_depth && d <= pc.zb_max_depth &&
                           !((pc.zb_mode & CP_ZB_SKIP_ZERO) != 0u && d == 0.0)) {
                    uint bits = cp_zb_order(d);
                    uint index = pc.zb_index0 + i;
                    int iu = int(fu), iv = int(fv), rr = int(pc.zb_radius);
                    int x0 = max(iu - rr, 0), x1 = min(iu + rr + 1, int(pc.zb_width));
                    int y0 = max(iv - rr, int(pc.zb_row0));
                    int y1 = min(iv + rr + 1, int(pc.zb_row0 + pc.zb_rows));
                    for (int y = y0; y < y1; y++)
                        for (int x = x0; x < x1; x++)
                            cp_zb_write(uint(y - int(pc.zb_row0)) * pc.zb_width + uint(x), bits,
                                        index);
                }
            }
        }
        cp_count(status);
    }
    cp_counts_end();
}
