/* The library's small fixed-size functions (homogeneous coordinates, 2D and 3D transforms,
 * rotations, poses, target views) as module functions, from one table: each entry names
 * the C function, its arguments' kinds and its result's kind, and a one-line thunk calls
 * it. One generic path parses the arguments (any nested sequence or array of the right
 * shape, through numpy.asarray), calls the thunk and builds the result, so that a function
 * added to the table needs no code of its own. */
#include <string.h>

#include "camproj_python.h"

/* A value of any kind: the library's types are plain doubles, read and written through the
 * member of their kind. */
typedef union value {
    double d[16];
    camproj_vec2 v2;
    camproj_vec3 v3;
    camproj_vec4 v4;
    camproj_quat q;
    camproj_mat3 m3;
    camproj_mat4 m4;
    camproj_mat34 m34;
    camproj_shear3 shear;
    camproj_pose pose;
    camproj_extrinsics ext;
    camproj_intrinsics k;
    camproj_view_fov_limits limits;
    struct {
        camproj_vec3 a, b;
    } pair;
    struct {
        camproj_vec3 axis;
        double angle;
    } axis_angle;
    struct {
        camproj_intrinsics k;
        camproj_extrinsics ext;
        camproj_vec3 centre;
    } decomposition;
    int flag;
    uint32_t u32;
    camproj_view_projection projection;
} value;

typedef enum kind {
    K_NONE,       /* no result: None (a check that raises on failure) */
    K_SCALAR,     /* float */
    K_UINT32,     /* int in [0, 2^32) */
    K_VEC2,       /* (2,) */
    K_VEC3,       /* (3,) */
    K_VEC4,       /* (4,) */
    K_QUAT,       /* (4,): w, x, y, z */
    K_MAT3,       /* (3, 3) */
    K_MAT4,       /* (4, 4) */
    K_MAT34,      /* (3, 4) */
    K_SHEAR,      /* (6,): xy, xz, yx, yz, zx, zy */
    K_POSE,       /* Pose(R, t): camera to world */
    K_EXTRINSICS, /* Extrinsics(R, t): world to camera */
    K_BOOL,       /* result only */
    K_K,          /* result only: K (3, 3) of intrinsics */
    K_AXIS_ANGLE, /* result only: (axis (3,), angle) */
    K_RVEC_TVEC,  /* result only: (rvec (3,), tvec (3,)) */
    K_DECOMPOSITION, /* result only: (K, Extrinsics, centre) */
    K_FOV_LIMITS, /* result only: ((max_x, included), (max_y, included)) */
    K_PROJECTION, /* argument only: a view projection's name */
} kind;

typedef camproj_status (*thunk)(const value *a, value *r);

typedef struct entry {
    const char *name;
    thunk call;
    kind result;
    kind args[5];
    const char *arg_names[5];
    const char *doc;
} entry;

#define A0 a[0]
#define A1 a[1]
#define A2 a[2]

static camproj_status t_to_homogeneous2(const value *a, value *r) { return camproj_to_homogeneous2(A0.v2, &r->v3); }
static camproj_status t_to_homogeneous3(const value *a, value *r) { return camproj_to_homogeneous3(A0.v3, &r->v4); }
static camproj_status t_from_homogeneous2(const value *a, value *r) { return camproj_from_homogeneous2(A0.v3, &r->v2); }
static camproj_status t_from_homogeneous3(const value *a, value *r) { return camproj_from_homogeneous3(A0.v4, &r->v3); }
static camproj_status t_normalize_homogeneous2(const value *a, value *r) { return camproj_normalize_homogeneous2(A0.v3, &r->v3); }
static camproj_status t_normalize_homogeneous3(const value *a, value *r) { return camproj_normalize_homogeneous3(A0.v4, &r->v4); }
static camproj_status t_homogeneous2_equivalent(const value *a, value *r) { return camproj_homogeneous2_equivalent(A0.v3, A1.v3, A2.d[0], &r->flag); }
static camproj_status t_homogeneous3_equivalent(const value *a, value *r) { return camproj_homogeneous3_equivalent(A0.v4, A1.v4, A2.d[0], &r->flag); }

static camproj_status t_mat4_identity(const value *a, value *r) { (void)a; r->m4 = camproj_mat4_identity(); return CAMPROJ_OK; }
static camproj_status t_mat4_translation(const value *a, value *r) { return camproj_mat4_translation(A0.v3, &r->m4); }
static camproj_status t_mat4_scaling(const value *a, value *r) { return camproj_mat4_scaling(A0.v3, &r->m4); }
static camproj_status t_mat4_rotation_x(const value *a, value *r) { return camproj_mat4_rotation_x(A0.d[0], &r->m4); }
static camproj_status t_mat4_rotation_y(const value *a, value *r) { return camproj_mat4_rotation_y(A0.d[0], &r->m4); }
static camproj_status t_mat4_rotation_z(const value *a, value *r) { return camproj_mat4_rotation_z(A0.d[0], &r->m4); }
static camproj_status t_mat4_rotation_axis(const value *a, value *r) { return camproj_mat4_rotation_axis(A0.v3, A1.d[0], &r->m4); }
static camproj_status t_mat4_shear(const value *a, value *r) { return camproj_mat4_shear(A0.shear, &r->m4); }
static camproj_status t_mat4_from_linear(const value *a, value *r) { return camproj_mat4_from_linear(A0.m3, A1.v3, &r->m4); }
static camproj_status t_mat3_identity(const value *a, value *r) { (void)a; r->m3 = camproj_mat3_identity(); return CAMPROJ_OK; }
static camproj_status t_mat3_translation(const value *a, value *r) { return camproj_mat3_translation(A0.v2, &r->m3); }
static camproj_status t_mat3_scaling(const value *a, value *r) { return camproj_mat3_scaling(A0.v2, &r->m3); }
static camproj_status t_mat3_rotation(const value *a, value *r) { return camproj_mat3_rotation(A0.d[0], &r->m3); }
static camproj_status t_mat3_shear(const value *a, value *r) { return camproj_mat3_shear(A0.d[0], A1.d[0], &r->m3); }
static camproj_status t_mat4_multiply(const value *a, value *r) { return camproj_mat4_multiply(A0.m4, A1.m4, &r->m4); }
static camproj_status t_mat3_multiply(const value *a, value *r) { return camproj_mat3_multiply(A0.m3, A1.m3, &r->m3); }
static camproj_status t_mat4_transform_point(const value *a, value *r) { return camproj_mat4_transform_point(A0.m4, A1.v3, &r->v3); }
static camproj_status t_mat4_transform_homogeneous(const value *a, value *r) { return camproj_mat4_transform_homogeneous(A0.m4, A1.v4, &r->v4); }
static camproj_status t_mat3_transform_point(const value *a, value *r) { return camproj_mat3_transform_point(A0.m3, A1.v2, &r->v2); }
static camproj_status t_mat4_inverse(const value *a, value *r) { return camproj_mat4_inverse(A0.m4, &r->m4); }
static camproj_status t_mat3_inverse(const value *a, value *r) { return camproj_mat3_inverse(A0.m3, &r->m3); }
static camproj_status t_mat4_inverse_translation(const value *a, value *r) { return camproj_mat4_inverse_translation(A0.m4, &r->m4); }
static camproj_status t_mat4_inverse_scaling(const value *a, value *r) { return camproj_mat4_inverse_scaling(A0.m4, &r->m4); }
static camproj_status t_mat4_inverse_rotation(const value *a, value *r) { return camproj_mat4_inverse_rotation(A0.m4, &r->m4); }
static camproj_status t_mat4_inverse_rigid(const value *a, value *r) { return camproj_mat4_inverse_rigid(A0.m4, &r->m4); }
static camproj_status t_mat4_about_point(const value *a, value *r) { return camproj_mat4_about_point(A0.m4, A1.v3, &r->m4); }
static camproj_status t_mat3_about_point(const value *a, value *r) { return camproj_mat3_about_point(A0.m3, A1.v2, &r->m3); }
static camproj_status t_mat3_transpose(const value *a, value *r) { r->m3 = camproj_mat3_transpose(A0.m3); return CAMPROJ_OK; }
static camproj_status t_mat3_determinant(const value *a, value *r) { r->d[0] = camproj_mat3_determinant(A0.m3); return CAMPROJ_OK; }
static camproj_status t_mat4_linear_part(const value *a, value *r) { r->m3 = camproj_mat4_linear_part(A0.m4); return CAMPROJ_OK; }

static camproj_status t_rotation_x(const value *a, value *r) { return camproj_rotation_x(A0.d[0], &r->m3); }
static camproj_status t_rotation_y(const value *a, value *r) { return camproj_rotation_y(A0.d[0], &r->m3); }
static camproj_status t_rotation_z(const value *a, value *r) { return camproj_rotation_z(A0.d[0], &r->m3); }
static camproj_status t_rotation_from_axis_angle(const value *a, value *r) { return camproj_rotation_from_axis_angle(A0.v3, A1.d[0], &r->m3); }
static camproj_status t_rotation_to_axis_angle(const value *a, value *r) { return camproj_rotation_to_axis_angle(A0.m3, &r->axis_angle.axis, &r->axis_angle.angle); }
static camproj_status t_rotation_from_rvec(const value *a, value *r) { return camproj_rotation_from_rvec(A0.v3, &r->m3); }
static camproj_status t_rotation_to_rvec(const value *a, value *r) { return camproj_rotation_to_rvec(A0.m3, &r->v3); }
static camproj_status t_rotation_from_quaternion(const value *a, value *r) { return camproj_rotation_from_quaternion(A0.q, &r->m3); }
static camproj_status t_rotation_to_quaternion(const value *a, value *r) { return camproj_rotation_to_quaternion(A0.m3, &r->q); }
static camproj_status t_rotation_validate(const value *a, value *r) { (void)r; return camproj_rotation_validate(A0.m3); }

static camproj_status t_extrinsics_identity(const value *a, value *r) { (void)a; r->ext = camproj_extrinsics_identity(); return CAMPROJ_OK; }
static camproj_status t_extrinsics_from_pose(const value *a, value *r) { return camproj_extrinsics_from_pose(&A0.pose, &r->ext); }
static camproj_status t_pose_from_extrinsics(const value *a, value *r) { return camproj_pose_from_extrinsics(&A0.ext, &r->pose); }
static camproj_status t_extrinsics_from_rvec_tvec(const value *a, value *r) { return camproj_extrinsics_from_rvec_tvec(A0.v3, A1.v3, &r->ext); }
static camproj_status t_extrinsics_to_rvec_tvec(const value *a, value *r) { return camproj_extrinsics_to_rvec_tvec(&A0.ext, &r->pair.a, &r->pair.b); }
static camproj_status t_extrinsics_to_matrix(const value *a, value *r) { return camproj_extrinsics_to_matrix(&A0.ext, &r->m4); }
static camproj_status t_extrinsics_from_matrix(const value *a, value *r) { return camproj_extrinsics_from_matrix(A0.m4, &r->ext); }
static camproj_status t_pose_to_matrix(const value *a, value *r) { return camproj_pose_to_matrix(&A0.pose, &r->m4); }
static camproj_status t_pose_from_matrix(const value *a, value *r) { return camproj_pose_from_matrix(A0.m4, &r->pose); }
static camproj_status t_pose_from_quaternion(const value *a, value *r) { return camproj_pose_from_quaternion(A0.q, A1.v3, &r->pose); }
static camproj_status t_pose_look_at(const value *a, value *r) { return camproj_pose_look_at(A0.v3, A1.v3, A2.v3, &r->pose); }
static camproj_status t_world_to_camera(const value *a, value *r) { return camproj_world_to_camera(&A0.ext, A1.v3, &r->v3); }
static camproj_status t_camera_to_world(const value *a, value *r) { return camproj_camera_to_world(&A0.ext, A1.v3, &r->v3); }
static camproj_status t_decompose_projection_matrix(const value *a, value *r) { return camproj_decompose_projection_matrix(A0.m34, &r->decomposition.k, &r->decomposition.ext, &r->decomposition.centre); }

static camproj_status t_view_rotation(const value *a, value *r) { return camproj_view_rotation(A0.d[0], A1.d[0], A2.d[0], &r->m3); }
static camproj_status t_view_intrinsics(const value *a, value *r) { return camproj_view_intrinsics(A0.projection, A1.u32, A2.u32, a[3].d[0], a[4].d[0], &r->k); }
static camproj_status t_view_fov_limits_of(const value *a, value *r) { return camproj_view_fov_limits_of(A0.projection, &r->limits); }

#define E(fn, res, ...) {#fn, t_##fn, res, __VA_ARGS__}
/* Entries: name, thunk, result, argument kinds, argument names, docstring's text. */
static const entry entries[] = {
    E(to_homogeneous2, K_VEC3, {K_VEC2}, {"p"}, "(x, y) -> (x, y, 1)."),
    E(to_homogeneous3, K_VEC4, {K_VEC3}, {"p"}, "(x, y, z) -> (x, y, z, 1)."),
    E(from_homogeneous2, K_VEC2, {K_VEC3}, {"h"}, "(x, y, w) -> (x / w, y / w); AtInfinityError when w is 0."),
    E(from_homogeneous3, K_VEC3, {K_VEC4}, {"h"}, "(x, y, z, w) -> (x, y, z) / w; AtInfinityError when w is 0."),
    E(normalize_homogeneous2, K_VEC3, {K_VEC3}, {"h"}, "h scaled to w = 1."),
    E(normalize_homogeneous3, K_VEC4, {K_VEC4}, {"h"}, "h scaled to w = 1."),
    E(homogeneous2_equivalent, K_BOOL, {K_VEC3, K_VEC3, K_SCALAR}, {"a", "b", "rel_tol"}, "Whether a and b are the same point up to scale (relative tolerance rel_tol)."),
    E(homogeneous3_equivalent, K_BOOL, {K_VEC4, K_VEC4, K_SCALAR}, {"a", "b", "rel_tol"}, "Whether a and b are the same point up to scale (relative tolerance rel_tol)."),
    E(mat4_identity, K_MAT4, {K_NONE}, {NULL}, "The 4x4 identity."),
    E(mat4_translation, K_MAT4, {K_VEC3}, {"t"}, "Translation by t."),
    E(mat4_scaling, K_MAT4, {K_VEC3}, {"s"}, "Scaling by s along x, y, z."),
    E(mat4_rotation_x, K_MAT4, {K_SCALAR}, {"angle"}, "Rotation about x by angle (radians, right-handed)."),
    E(mat4_rotation_y, K_MAT4, {K_SCALAR}, {"angle"}, "Rotation about y by angle (radians, right-handed)."),
    E(mat4_rotation_z, K_MAT4, {K_SCALAR}, {"angle"}, "Rotation about z by angle (radians, right-handed)."),
    E(mat4_rotation_axis, K_MAT4, {K_VEC3, K_SCALAR}, {"axis", "angle"}, "Rotation about axis (any length but 0) by angle: Rodrigues' formula."),
    E(mat4_shear, K_MAT4, {K_SHEAR}, {"shear"}, "Shear (xy, xz, yx, yz, zx, zy): x' = x + xy y + xz z, and so on."),
    E(mat4_from_linear, K_MAT4, {K_MAT3, K_VEC3}, {"linear", "t"}, "[linear | t; 0 0 0 1]."),
    E(mat3_identity, K_MAT3, {K_NONE}, {NULL}, "The 3x3 identity."),
    E(mat3_translation, K_MAT3, {K_VEC2}, {"t"}, "2D translation by t."),
    E(mat3_scaling, K_MAT3, {K_VEC2}, {"s"}, "2D scaling by s."),
    E(mat3_rotation, K_MAT3, {K_SCALAR}, {"angle"}, "2D rotation by angle about the origin (radians, counter-clockwise for y up)."),
    E(mat3_shear, K_MAT3, {K_SCALAR, K_SCALAR}, {"sx", "sy"}, "2D shear: x' = x + sx y, y' = y + sy x."),
    E(mat4_multiply, K_MAT4, {K_MAT4, K_MAT4}, {"a", "b"}, "a b: b applied first."),
    E(mat3_multiply, K_MAT3, {K_MAT3, K_MAT3}, {"a", "b"}, "a b: b applied first."),
    E(mat4_transform_point, K_VEC3, {K_MAT4, K_VEC3}, {"m", "p"}, "m applied to the point p (w = 1), divided by the result's w."),
    E(mat4_transform_homogeneous, K_VEC4, {K_MAT4, K_VEC4}, {"m", "h"}, "m h."),
    E(mat3_transform_point, K_VEC2, {K_MAT3, K_VEC2}, {"m", "p"}, "m applied to the 2D point p, divided by the result's w."),
    E(mat4_inverse, K_MAT4, {K_MAT4}, {"m"}, "The general inverse; SingularError for a singular m."),
    E(mat3_inverse, K_MAT3, {K_MAT3}, {"m"}, "The general inverse; SingularError for a singular m."),
    E(mat4_inverse_translation, K_MAT4, {K_MAT4}, {"m"}, "The inverse of a translation: its negated t (checked to be one)."),
    E(mat4_inverse_scaling, K_MAT4, {K_MAT4}, {"m"}, "The inverse of a scaling: reciprocal factors (checked to be one)."),
    E(mat4_inverse_rotation, K_MAT4, {K_MAT4}, {"m"}, "The inverse of a rotation: its transpose (checked to be one)."),
    E(mat4_inverse_rigid, K_MAT4, {K_MAT4}, {"m"}, "The inverse of [R | t]: [R^T | -R^T t] (checked to be rigid)."),
    E(mat4_about_point, K_MAT4, {K_MAT4, K_VEC3}, {"m", "p"}, "m about the point p: T(p) m T(-p)."),
    E(mat3_about_point, K_MAT3, {K_MAT3, K_VEC2}, {"m", "p"}, "m about the 2D point p: T(p) m T(-p)."),
    E(mat3_transpose, K_MAT3, {K_MAT3}, {"m"}, "m^T."),
    E(mat3_determinant, K_SCALAR, {K_MAT3}, {"m"}, "det(m)."),
    E(mat4_linear_part, K_MAT3, {K_MAT4}, {"m"}, "The upper-left 3x3 of m."),
    E(rotation_x, K_MAT3, {K_SCALAR}, {"angle"}, "The 3x3 rotation about x by angle (radians)."),
    E(rotation_y, K_MAT3, {K_SCALAR}, {"angle"}, "The 3x3 rotation about y by angle (radians)."),
    E(rotation_z, K_MAT3, {K_SCALAR}, {"angle"}, "The 3x3 rotation about z by angle (radians)."),
    E(rotation_from_axis_angle, K_MAT3, {K_VEC3, K_SCALAR}, {"axis", "angle"}, "Rodrigues' rotation about axis (normalised here) by angle."),
    E(rotation_to_axis_angle, K_AXIS_ANGLE, {K_MAT3}, {"R"}, "(axis, angle) of a rotation, angle in [0, pi]."),
    E(rotation_from_rvec, K_MAT3, {K_VEC3}, {"rvec"}, "cv2.Rodrigues: a rotation vector (axis times angle) to R."),
    E(rotation_to_rvec, K_VEC3, {K_MAT3}, {"R"}, "cv2.Rodrigues: R to its rotation vector."),
    E(rotation_from_quaternion, K_MAT3, {K_QUAT}, {"q"}, "R of the quaternion q = (w, x, y, z) (any non-zero length)."),
    E(rotation_to_quaternion, K_QUAT, {K_MAT3}, {"R"}, "The unit quaternion (w, x, y, z) of R, w >= 0."),
    E(rotation_validate, K_NONE, {K_MAT3}, {"R"}, "Raises InvalidArgumentError unless R is a rotation (orthonormal, det +1)."),
    E(extrinsics_identity, K_EXTRINSICS, {K_NONE}, {NULL}, "Extrinsics(R=I, t=0)."),
    E(extrinsics_from_pose, K_EXTRINSICS, {K_POSE}, {"pose"}, "The extrinsics (R* = R^T, t* = -R^T t) of a camera pose (R, t)."),
    E(pose_from_extrinsics, K_POSE, {K_EXTRINSICS}, {"extrinsics"}, "The camera pose (R = R*^T, t = -R*^T t*) of extrinsics (R*, t*)."),
    E(extrinsics_from_rvec_tvec, K_EXTRINSICS, {K_VEC3, K_VEC3}, {"rvec", "tvec"}, "Extrinsics from OpenCV's rvec, tvec."),
    E(extrinsics_to_rvec_tvec, K_RVEC_TVEC, {K_EXTRINSICS}, {"extrinsics"}, "(rvec, tvec) of extrinsics (OpenCV's)."),
    E(extrinsics_to_matrix, K_MAT4, {K_EXTRINSICS}, {"extrinsics"}, "[R* | t*; 0 0 0 1], world to camera."),
    E(extrinsics_from_matrix, K_EXTRINSICS, {K_MAT4}, {"m"}, "Extrinsics of a rigid 4x4 (checked)."),
    E(pose_to_matrix, K_MAT4, {K_POSE}, {"pose"}, "[R | t; 0 0 0 1], camera to world."),
    E(pose_from_matrix, K_POSE, {K_MAT4}, {"m"}, "The pose of a rigid 4x4 (checked)."),
    E(pose_from_quaternion, K_POSE, {K_QUAT, K_VEC3}, {"q", "centre"}, "Pose(R of q = (w, x, y, z), t = centre)."),
    E(pose_look_at, K_POSE, {K_VEC3, K_VEC3, K_VEC3}, {"eye", "target", "up"}, "The pose of a camera at eye whose z axis looks at target, y axis down away from up (OpenCV's axes)."),
    E(world_to_camera, K_VEC3, {K_EXTRINSICS, K_VEC3}, {"extrinsics", "x"}, "R* x + t*: a world point in the camera frame."),
    E(camera_to_world, K_VEC3, {K_EXTRINSICS, K_VEC3}, {"extrinsics", "x"}, "R*^T (x - t*): a camera-frame point in the world."),
    E(decompose_projection_matrix, K_DECOMPOSITION, {K_MAT34}, {"P"}, "(K, Extrinsics, centre) of a 3x4 P = K [R* | t*] (cv2.decomposeProjectionMatrix's, with R* a rotation)."),
    E(view_rotation, K_MAT3, {K_SCALAR, K_SCALAR, K_SCALAR}, {"yaw", "pitch", "roll"}, "The R of undistort_map / Undistorter for a view turned by yaw (about y, to the right), pitch (up) and roll (clockwise), radians."),
    E(view_intrinsics, K_K, {K_PROJECTION, K_UINT32, K_UINT32, K_SCALAR, K_SCALAR}, {"projection", "width", "height", "fov_x", "fov_y"}, "K of a width x height view whose projection (camproj.VIEW_PROJECTIONS) spans fov_x x fov_y radians."),
    E(view_fov_limits_of, K_FOV_LIMITS, {K_PROJECTION}, {"projection"}, "((max_x, max_x_included), (max_y, max_y_included)): the fields of view (radians) view_intrinsics accepts."),
};
#undef E

#define N_ENTRIES (sizeof entries / sizeof entries[0])

static PyTypeObject *pose_type, *extrinsics_type;

/* The kinds' names in camproj._camproj._TRANSFORMS, from which python/gen_stubs.py writes
 * the functions' type stubs. */
static const char *const kind_names[] = {
    [K_NONE] = "none", [K_SCALAR] = "scalar", [K_UINT32] = "uint32", [K_VEC2] = "vec2",
    [K_VEC3] = "vec3", [K_VEC4] = "vec4", [K_QUAT] = "quat", [K_MAT3] = "mat3", [K_MAT4] = "mat4",
    [K_MAT34] = "mat34", [K_SHEAR] = "shear", [K_POSE] = "pose", [K_EXTRINSICS] = "extrinsics",
    [K_BOOL] = "bool", [K_K] = "K", [K_AXIS_ANGLE] = "axis_angle", [K_RVEC_TVEC] = "rvec_tvec",
    [K_DECOMPOSITION] = "decomposition", [K_FOV_LIMITS] = "fov_limits", [K_PROJECTION] = "projection",
};

/* ((name, ((argument, kind), ...), result kind), ...) of every entry. */
static PyObject *table_description(void)
{
    PyObject *all = PyTuple_New((Py_ssize_t)N_ENTRIES);
    for (size_t i = 0; all && i < N_ENTRIES; i++) {
        const entry *e = &entries[i];
        int n = 0;
        while (n < 5 && e->args[n] != K_NONE)
            n++;
        PyObject *args = PyTuple_New(n);
        for (int j = 0; args && j < n; j++) {
            PyObject *pair = Py_BuildValue("(ss)", e->arg_names[j], kind_names[e->args[j]]);
            if (!pair)
                Py_CLEAR(args);
            else
                PyTuple_SET_ITEM(args, j, pair);
        }
        PyObject *item = args ? Py_BuildValue("(sNs)", e->name, args, kind_names[e->result]) : NULL;
        if (!item)
            Py_CLEAR(all);
        else
            PyTuple_SET_ITEM(all, (Py_ssize_t)i, item);
    }
    return all;
}

static unsigned kind_count(kind k, int *rows, int *cols)
{
    *cols = 0;
    switch (k) {
    case K_SCALAR: *rows = 1; return 1;
    case K_VEC2: *rows = 2; return 2;
    case K_VEC3: *rows = 3; return 3;
    case K_VEC4: case K_QUAT: *rows = 4; return 4;
    case K_SHEAR: *rows = 6; return 6;
    case K_MAT3: *rows = 3; *cols = 3; return 9;
    case K_MAT4: *rows = 4; *cols = 4; return 16;
    case K_MAT34: *rows = 3; *cols = 4; return 12;
    default: *rows = 0; return 0;
    }
}

/* A (R, t) pair: a Pose / Extrinsics or any 2-sequence. */
static int parse_rt(PyObject *obj, const char *arg, camproj_mat3 *r, camproj_vec3 *t)
{
    PyObject *seq = PySequence_Check(obj) ? PySequence_Fast(obj, "") : NULL;
    if (!seq || PySequence_Fast_GET_SIZE(seq) != 2) {
        Py_XDECREF(seq);
        PyErr_Clear();
        PyErr_Format(PyExc_TypeError, "%s must be a pair (R, t) of a 3x3 matrix and 3 numbers, not %.80s",
                     arg, Py_TYPE(obj)->tp_name);
        return -1;
    }
    char name[64];
    snprintf(name, sizeof name, "%s's R", arg);
    int rc = cpy_matrix(PySequence_Fast_GET_ITEM(seq, 0), name, 3, 3, &r->m[0][0]);
    snprintf(name, sizeof name, "%s's t", arg);
    if (rc == 0)
        rc = cpy_matrix(PySequence_Fast_GET_ITEM(seq, 1), name, 3, 0, &t->x);
    Py_DECREF(seq);
    return rc;
}

static int parse_arg(PyObject *obj, kind k, const char *arg, value *v)
{
    memset(v, 0, sizeof *v);
    int rows, cols;
    switch (k) {
    case K_SCALAR: {
        double d = PyFloat_AsDouble(obj);
        if (d == -1.0 && PyErr_Occurred()) {
            PyErr_Clear();
            PyErr_Format(PyExc_TypeError, "%s must be a number, not %.80s", arg, Py_TYPE(obj)->tp_name);
            return -1;
        }
        v->d[0] = d;
        return 0;
    }
    case K_UINT32: {
        unsigned long long u = PyLong_Check(obj) ? PyLong_AsUnsignedLongLong(obj) : (unsigned long long)-1;
        if (PyErr_Occurred() || !PyLong_Check(obj) || u > UINT32_MAX) {
            PyErr_Clear();
            PyErr_Format(PyExc_ValueError, "%s must be an integer in [0, 2^32)", arg);
            return -1;
        }
        v->u32 = (uint32_t)u;
        return 0;
    }
    case K_POSE:
        return parse_rt(obj, arg, &v->pose.R, &v->pose.t);
    case K_EXTRINSICS:
        return parse_rt(obj, arg, &v->ext.R, &v->ext.t);
    case K_PROJECTION: {
        int p = cpy_parse_choice(obj, arg, cpy_view_projection_names.names, -1);
        if (p < 0)
            return -1;
        v->projection = (camproj_view_projection)p;
        return 0;
    }
    default:
        kind_count(k, &rows, &cols);
        return cpy_matrix(obj, arg, rows, cols, v->d);
    }
}

static PyObject *rt_new(PyTypeObject *type, const camproj_mat3 *r, const camproj_vec3 *t)
{
    PyObject *o = PyStructSequence_New(type);
    if (!o)
        return NULL;
    PyObject *rm = cpy_matrix_new(&r->m[0][0], 3, 3), *tv = rm ? cpy_matrix_new(&t->x, 3, 0) : NULL;
    if (!tv) {
        Py_XDECREF(rm);
        Py_DECREF(o);
        return NULL;
    }
    PyStructSequence_SET_ITEM(o, 0, rm);
    PyStructSequence_SET_ITEM(o, 1, tv);
    return o;
}

static PyObject *build_result(kind k, const value *r)
{
    int rows, cols;
    switch (k) {
    case K_NONE: Py_RETURN_NONE;
    case K_SCALAR: return PyFloat_FromDouble(r->d[0]);
    case K_BOOL: return PyBool_FromLong(r->flag);
    case K_POSE: return rt_new(pose_type, &r->pose.R, &r->pose.t);
    case K_EXTRINSICS: return rt_new(extrinsics_type, &r->ext.R, &r->ext.t);
    case K_K: return cpy_intrinsics_to_K(&r->k);
    case K_AXIS_ANGLE:
        return Py_BuildValue("(Nd)", cpy_matrix_new(&r->axis_angle.axis.x, 3, 0), r->axis_angle.angle);
    case K_RVEC_TVEC:
        return Py_BuildValue("(NN)", cpy_matrix_new(&r->pair.a.x, 3, 0), cpy_matrix_new(&r->pair.b.x, 3, 0));
    case K_DECOMPOSITION:
        return Py_BuildValue("(NNN)", cpy_intrinsics_to_K(&r->decomposition.k),
                             rt_new(extrinsics_type, &r->decomposition.ext.R, &r->decomposition.ext.t),
                             cpy_matrix_new(&r->decomposition.centre.x, 3, 0));
    case K_FOV_LIMITS:
        return Py_BuildValue("((dO)(dO))", r->limits.max_x, r->limits.max_x_included ? Py_True : Py_False,
                             r->limits.max_y, r->limits.max_y_included ? Py_True : Py_False);
    default:
        kind_count(k, &rows, &cols);
        return cpy_matrix_new(r->d, rows, cols);
    }
}

/* The one path of every entry: self is the entry's index. */
static PyObject *call_entry(PyObject *self, PyObject *args, PyObject *kw)
{
    const entry *e = &entries[PyLong_AsSize_t(self)];
    int n = 0;
    while (n < 5 && e->args[n] != K_NONE)
        n++;
    const kind *kinds = e->args;
    const char *const *names = e->arg_names;
    Py_ssize_t given = PyTuple_GET_SIZE(args);
    if (given > n) {
        PyErr_Format(PyExc_TypeError, "%s() takes %d arguments (%zd given)", e->name, n, given);
        return NULL;
    }
    value a[5], r;
    memset(a, 0, sizeof a);
    for (int i = 0; i < n; i++) {
        PyObject *obj = i < given ? PyTuple_GET_ITEM(args, i) : NULL;
        if (kw) {
            PyObject *k = PyDict_GetItemString(kw, names[i]);
            if (k && obj) {
                PyErr_Format(PyExc_TypeError, "%s() got argument %s twice", e->name, names[i]);
                return NULL;
            }
            if (k)
                obj = k;
        }
        if (!obj) {
            PyErr_Format(PyExc_TypeError, "%s() missing argument %s", e->name, names[i]);
            return NULL;
        }
        if (parse_arg(obj, kinds[i], names[i], &a[i]) < 0)
            return NULL;
    }
    if (kw) {
        Py_ssize_t used = 0;
        for (int i = 0; i < n; i++)
            used += PyDict_GetItemString(kw, names[i]) != NULL;
        if (used != PyDict_GET_SIZE(kw)) {
            PyErr_Format(PyExc_TypeError, "%s() got an unexpected keyword argument", e->name);
            return NULL;
        }
    }
    memset(&r, 0, sizeof r);
    camproj_status s = e->call(a, &r);
    if (s != CAMPROJ_OK)
        return cpy_raise(s);
    return build_result(e->result, &r);
}

static PyMethodDef defs[N_ENTRIES];
static char docs[N_ENTRIES][512];

int cpy_transforms_init(PyObject *module)
{
    static PyStructSequence_Field pose_fields[] = {
        {"R", "(3, 3) float64: the camera's axes in the world (its columns)"},
        {"t", "(3,) float64: the camera centre in the world, world units"},
        {NULL, NULL}};
    static PyStructSequence_Field ext_fields[] = {
        {"R", "(3, 3) float64: world to camera rotation (R* = R^T of the pose)"},
        {"t", "(3,) float64: the world origin in the camera frame (OpenCV's tvec)"},
        {NULL, NULL}};
    static PyStructSequence_Desc pose_desc = {"camproj.Pose",
        "A camera pose (camera to world): X_w = R X_c + t.", pose_fields, 2};
    static PyStructSequence_Desc ext_desc = {"camproj.Extrinsics",
        "Extrinsics (world to camera): X_c = R X_w + t, OpenCV's rvec/tvec.", ext_fields, 2};
    pose_type = PyStructSequence_NewType(&pose_desc);
    extrinsics_type = pose_type ? PyStructSequence_NewType(&ext_desc) : NULL;
    if (!extrinsics_type || PyModule_AddObjectRef(module, "Pose", (PyObject *)pose_type) < 0 ||
        PyModule_AddObjectRef(module, "Extrinsics", (PyObject *)extrinsics_type) < 0)
        return -1;
    PyObject *table = table_description();
    if (!table || PyModule_AddObject(module, "_TRANSFORMS", table) < 0) {
        Py_XDECREF(table);
        return -1;
    }
    for (size_t i = 0; i < N_ENTRIES; i++) {
        const entry *e = &entries[i];
        char sig[256] = "";
        size_t len = 0;
        for (int j = 0; j < 5 && e->args[j] != K_NONE; j++)
            len += (size_t)snprintf(sig + len, sizeof sig - len, "%s%s", j ? ", " : "", e->arg_names[j]);
        snprintf(docs[i], sizeof docs[i], "%s(%s)\n--\n\n%s", e->name, sig, e->doc);
        defs[i] = (PyMethodDef){e->name, (PyCFunction)(void (*)(void))call_entry,
                                METH_VARARGS | METH_KEYWORDS, docs[i]};
        PyObject *index = PyLong_FromSize_t(i), *module_name = PyModule_GetNameObject(module);
        PyObject *fn = index && module_name ? PyCFunction_NewEx(&defs[i], index, module_name) : NULL;
        Py_XDECREF(index);
        Py_XDECREF(module_name);
        if (!fn || PyModule_AddObject(module, e->name, fn) < 0) {
            Py_XDECREF(fn);
            return -1;
        }
    }
    return 0;
}
