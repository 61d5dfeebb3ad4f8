/* camera: the one pinhole camera both renderers use.
 *
 * Pixel (x, y) of a W x H image is the ray through the pixel centre
 * (x + 0.5, y + 0.5), row 0 at the top of the image. The SSAO renderer's
 * view and projection matrices and the reference's primary rays both come
 * from this struct, so a pixel is the same ray in both.
 *
 * Coordinates are relative to the scene's origin (scene.origin), in double:
 * a room 1e6 away from the world origin is rendered as precisely as one at
 * the origin. Matrices are column-major, OpenGL conventions (view space looks
 * down -z, clip z in [-1, 1], or [0, 1] reversed).
 */
#ifndef CAMERA_H
#define CAMERA_H

typedef struct camera {
    int width, height;        /* pixels */
    double eye[3];            /* relative to the scene origin */
    double right[3], up[3];   /* view-space x and y axes */
    double forward[3];        /* viewing direction (view-space -z) */
    double yfov;              /* vertical field of view, radians */
    double znear, zfar;       /* view-space depths of the clip planes */
} camera;

/* Builds the basis from eye, target and up (up need not be orthogonal).
 * Returns -1 when eye == target or up is parallel to the view direction. */
int camera_look_at(camera *cam, const double eye[3], const double target[3],
                   const double up[3]);

/* World (scene-relative) to view space. */
void camera_view_matrix(const camera *cam, double m[16]);

/* Perspective projection. reversed_z: depth 1 at the near plane and 0 at the
 * far plane (for a float depth buffer with glClipControl ZERO_TO_ONE). */
void camera_proj_matrix(const camera *cam, int reversed_z, double m[16]);

/* The ray through image position (px, py) in pixels: the centre of pixel
 * (x, y) is (x + 0.5, y + 0.5). dir is normalised. */
void camera_ray(const camera *cam, double px, double py, double org[3], double dir[3]);

/* Projects a point to image position and view depth; returns 0 when the
 * point is behind the camera. */
int camera_project(const camera *cam, const double p[3], double *px, double *py,
                   double *depth);

/* View-space depth along the viewing axis (positive in front). */
double camera_view_depth(const camera *cam, const double p[3]);

/* A one-line description for metadata: "eye=... forward=... yfov=...". */
void camera_describe(const camera *cam, char *buf, int size);

/* The camera a description of camera_describe's form ("size=WxH eye=...
 * forward=... up=... yfov_deg=... near=... far=...", as an image's header
 * records it) stands for; -1 when it is not one. */
int camera_parse(const char *desc, camera *cam);

/* Small matrix helpers, column-major 4x4. */
void mat4_mul(const double a[16], const double b[16], double out[16]);
int mat4_invert(const double m[16], double out[16]);

#endif
