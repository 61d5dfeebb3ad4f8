#include "camera.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

static double dot3(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static void cross3(const double a[3], const double b[3], double out[3])
{
    double r[3] = {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                   a[0] * b[1] - a[1] * b[0]};
    memcpy(out, r, sizeof r);
}

static int normalize3(double v[3])
{
    double len = sqrt(dot3(v, v));
    if (!(len > 0.0) || !isfinite(len))
        return -1;
    v[0] /= len, v[1] /= len, v[2] /= len;
    return 0;
}

int camera_look_at(camera *cam, const double eye[3], const double target[3],
                   const double up[3])
{
    double f[3] = {target[0] - eye[0], target[1] - eye[1], target[2] - eye[2]};
    double u[3] = {up[0], up[1], up[2]};
    double r[3];
    if (normalize3(f) != 0 || normalize3(u) != 0)
        return -1;
    cross3(f, u, r);
    if (sqrt(dot3(r, r)) < 1e-9)
        return -1;
    normalize3(r);
    cross3(r, f, u);
    memcpy(cam->eye, eye, sizeof cam->eye);
    memcpy(cam->forward, f, sizeof f);
    memcpy(cam->right, r, sizeof r);
    memcpy(cam->up, u, sizeof u);
    return 0;
}

void camera_view_matrix(const camera *cam, double m[16])
{
    const double *r = cam->right, *u = cam->up, *f = cam->forward, *e = cam->eye;
    /* Rows: right, up, -forward; translation moves the eye to the origin. */
    double v[16] = {r[0], u[0], -f[0], 0, r[1], u[1], -f[1], 0,
                    r[2], u[2], -f[2], 0, -dot3(r, e), -dot3(u, e), dot3(f, e), 1};
    memcpy(m, v, sizeof v);
}

void camera_proj_matrix(const camera *cam, int reversed_z, double m[16])
{
    double t = tan(cam->yfov * 0.5);
    double aspect = (double)cam->width / cam->height;
    double n = cam->znear, f = cam->zfar;
    memset(m, 0, 16 * sizeof *m);
    m[0] = 1.0 / (aspect * t);
    m[5] = 1.0 / t;
    m[11] = -1.0;
    if (reversed_z) {
        /* z_ndc in [0, 1]: n -> 1, f -> 0 (precision where float has it). */
        m[10] = n / (f - n);
        m[14] = f * n / (f - n);
    } else {
        m[10] = -(f + n) / (f - n);
        m[14] = -2.0 * f * n / (f - n);
    }
}

void camera_ray(const camera *cam, double px, double py, double org[3], double dir[3])
{
    double t = tan(cam->yfov * 0.5);
    double aspect = (double)cam->width / cam->height;
    double sx = (2.0 * px / cam->width - 1.0) * t * aspect;
    double sy = (1.0 - 2.0 * py / cam->height) * t; /* row 0 at the top */
    for (int i = 0; i < 3; i++) {
        org[i] = cam->eye[i];
        dir[i] = cam->forward[i] + sx * cam->right[i] + sy * cam->up[i];
    }
    normalize3(dir);
}

double camera_view_depth(const camera *cam, const double p[3])
{
    double d[3] = {p[0] - cam->eye[0], p[1] - cam->eye[1], p[2] - cam->eye[2]};
    return dot3(d, cam->forward);
}

int camera_project(const camera *cam, const double p[3], double *px, double *py,
                   double *depth)
{
    double d[3] = {p[0] - cam->eye[0], p[1] - cam->eye[1], p[2] - cam->eye[2]};
    double z = dot3(d, cam->forward);
    if (!(z > 0.0))
        return 0;
    double t = tan(cam->yfov * 0.5);
    double aspect = (double)cam->width / cam->height;
    double sx = dot3(d, cam->right) / (z * t * aspect);
    double sy = dot3(d, cam->up) / (z * t);
    *px = (sx + 1.0) * 0.5 * cam->width;
    *py = (1.0 - sy) * 0.5 * cam->height;
    if (depth)
        *depth = z;
    return 1;
}

void camera_describe(const camera *cam, char *buf, int size)
{
    snprintf(buf, (size_t)size,
             "size=%dx%d eye=%.9g,%.9g,%.9g forward=%.9g,%.9g,%.9g up=%.9g,%.9g,%.9g "
             "yfov_deg=%.9g near=%.9g far=%.9g",
             cam->width, cam->height, cam->eye[0], cam->eye[1], cam->eye[2], cam->forward[0],
             cam->forward[1], cam->forward[2], cam->up[0], cam->up[1], cam->up[2],
             cam->yfov * 180.0 / M_PI, cam->znear, cam->zfar);
}

void mat4_mul(const double a[16], const double b[16], double out[16])
{
    double r[16];
    for (int c = 0; c < 4; c++)
        for (int row = 0; row < 4; row++) {
            double s = 0;
            for (int k = 0; k < 4; k++)
                s += a[k * 4 + row] * b[c * 4 + k];
            r[c * 4 + row] = s;
        }
    memcpy(out, r, sizeof r);
}

int mat4_invert(const double m[16], double out[16])
{
    /* Gauss-Jordan with partial pivoting on [m | I]. */
    double a[4][8];
    for (int r = 0; r < 4; r++)
        for (int c = 0; c < 4; c++) {
            a[r][c] = m[c * 4 + r];
            a[r][c + 4] = (r == c);
        }
    for (int c = 0; c < 4; c++) {
        int piv = c;
        for (int r = c + 1; r < 4; r++)
            if (fabs(a[r][c]) > fabs(a[piv][c]))
                piv = r;
        if (a[piv][c] == 0.0)
            return -1;
        for (int k = 0; k < 8; k++) {
            double t = a[c][k];
            a[c][k] = a[piv][k];
            a[piv][k] = t;
        }
        double inv = 1.0 / a[c][c];
        for (int k = 0; k < 8; k++)
            a[c][k] *= inv;
        for (int r = 0; r < 4; r++) {
            if (r == c)
                continue;
            double f = a[r][c];
            for (int k = 0; k < 8; k++)
                a[r][k] -= f * a[c][k];
        }
    }
    for (int r = 0; r < 4; r++)
        for (int c = 0; c < 4; c++)
            out[c * 4 + r] = a[r][c + 4];
    return 0;
}

int camera_parse(const char *desc, camera *cam)
{
    double e[3], f[3], u[3], yfov, zn, zf;
    int w, h, used = 0;
    if (!desc || sscanf(desc, "size=%dx%d eye=%lf,%lf,%lf forward=%lf,%lf,%lf up=%lf,%lf,%lf yfov_deg=%lf near=%lf "
                              "far=%lf%n",
                        &w, &h, &e[0], &e[1], &e[2], &f[0], &f[1], &f[2], &u[0], &u[1], &u[2], &yfov, &zn, &zf,
                        &used) != 14 ||
        desc[used] != '\0' || w < 1 || h < 1 || !(yfov > 0 && yfov < 180) || !(zn > 0) || !(zf > zn))
        return -1;
    double t[3] = {e[0] + f[0], e[1] + f[1], e[2] + f[2]};
    if (camera_look_at(cam, e, t, u) != 0)
        return -1;
    cam->width = w, cam->height = h, cam->yfov = yfov * M_PI / 180.0, cam->znear = zn, cam->zfar = zf;
    return 0;
}
