/* Links against an installed camproj and projects one point. */
#include <camproj/camproj.h>
#include <math.h>
#include <stdio.h>

int main(void)
{
    camproj_intrinsics k;
    camproj_camera cam;
    camproj_vec2 px;
    camproj_point_status st;
    if (camproj_intrinsics_from_pixels(500, 500, 0, 320, 240, &k) != CAMPROJ_OK ||
        camproj_camera_init_perspective(&k, NULL, NULL, 640, 480, &cam) != CAMPROJ_OK ||
        camproj_project_point(&cam, (camproj_vec3){0.1, -0.2, 2.0}, &px, NULL, &st) != CAMPROJ_OK)
        return 1;
    printf("camproj %s: (%.3f, %.3f) %s\n", camproj_version_string(), px.x, px.y,
           camproj_point_status_name(st));
    return (fabs(px.x - 345.0) < 1e-9 && fabs(px.y - 190.0) < 1e-9) ? 0 : 1;
}
