/* external: a sweep's renderer that is a command (reports/README.md, "Your
 * own AO"): an engine, a script, anything that draws an AO image of a glTF
 * scene from a camera it is told.
 *
 * ext_render() runs the command once for one point: its words with their
 * {placeholders} filled in (no shell: each word is one argument, so a scene
 * name can never become code), in its own process group, stdin from
 * /dev/null, stdout and stderr to files in a work folder; past the
 * renderer's timeout the group is killed. The image it leaves is checked
 * (the size, the channel, every value finite, a visibility in [0, 1] on
 * the reference's surface) and becomes an image of the suite's own: "ao"
 * (decoded), and the reference's mask and depth, so that it is scored on
 * exactly the pixels a built-in point is.
 *
 * ext_check_conventions() draws the bundled room with the renderer
 * before a sweep uses it and refuses (exit 2) one whose image is flipped,
 * mirrored, a pixel off or drawn with the other field-of-view axis.
 */
#ifndef EXTERNAL_H
#define EXTERNAL_H

#include "ao_error.h"
#include "camera.h"
#include "image.h"
#include "scene.h"
#include "ssao.h"
#include "sweep.h"

typedef struct ext_job {
    const sweep_renderer *r;
    const char *scene_path;   /* the glTF file */
    const scene *s;           /* for its origin: cameras are told in world coordinates */
    const camera *cam;
    double radius;            /* world units */
    uint32_t seed;
    const double *params;     /* r->param_count values */
    const char *point;        /* the point's id, for {point} and messages */
    const char *work;         /* a folder of its own: {out}, camera.json, stdout, stderr */
    const image *ref;         /* its mask and depth are the result's; NULL: none */
    ssao_frame_time *time;    /* NULL, or gets the run's times: reported, wall, CPU */
    int frame;                /* a path view's frame, for {frame}; 0 for a still view */
    double frame_time;        /* its time on the path (seconds), for {time} */
} ext_job;

/* Runs the job; *out gets the image ("ao", "mask", "depth" and metadata:
 * ssaoval.renderer, ssaoval.renderer_hash, ssaoval.command, and the time as
 * ssaoval.timing.frame_seconds with ssaoval.timing.clock the renderer's
 * "timing"). Failure: -1, err naming the point and the command's last line
 * of stderr (AO_ERR_RUNTIME: exit 1). */
int ext_render(const ext_job *job, image **out, ao_error *err);

/* Records n runs' times in img as the built-in renderer records its
 * rounds (ssaoval.timing.*: the median of the reported time, its
 * quartiles over the runs, the same by wall and CPU clock). */
void ext_record_times(const sweep_renderer *r, const ssao_frame_time *runs, int n, const char *order,
                      image *img);

/* Draws the bundled room (scenes_dir/room.gltf) with r at its first
 * parameters and compares it with the reference under each likely mistake;
 * 0 when its own orientation fits best, else -1 (AO_ERR_INPUT) naming the
 * mistake that fits. The verdict is cached in cache_dir by the renderer's
 * source hash. */
int ext_check_conventions(const sweep_renderer *r, const char *scenes_dir, const char *cache_dir,
                          ao_error *err);

/* A command's depth agrees with the reference's within this fraction of
 * it: one first surface (Cycles' Z and the reference's: 1e-6 on the room). */
#define EXT_DEPTH_AGREE 0.01

#endif
