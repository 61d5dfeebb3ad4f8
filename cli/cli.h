/* cli: flag parsing shared by the subcommands. The CLI only parses flags and
 * calls the modules; errors are printed here, as "ssaoval: MSG". */
#ifndef CLI_H
#define CLI_H

#include <getopt.h>

#include "ao_error.h"
#include "scene.h"

/* Exit codes. */
enum { CLI_OK = 0, CLI_FAIL = 1, CLI_USAGE = 2 };

/* Prints "ssaoval: MSG" and returns err->code (1 or 2). */
int cli_fail(const ao_error *err);
/* Prints "ssaoval: CMD: MSG" for bad usage and returns 2. */
int cli_usage_error(const char *cmd, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

/* The camera flags every rendering subcommand takes; option values from
 * CLI_OPT_CAMERA. */
enum {
    CLI_OPT_CAMERA = 1000,
    CLI_OPT_LOOK_FROM,
    CLI_OPT_LOOK_AT,
    CLI_OPT_UP,
    CLI_OPT_YFOV,
    CLI_OPT_AUTO_CAMERA,
    CLI_OPT_SIZE,
    CLI_OPT_NEAR,
    CLI_OPT_FAR,
    CLI_OPT_FIRST_FREE
};
#define CLI_CAMERA_OPTIONS                                                                   \
    {"camera", required_argument, 0, CLI_OPT_CAMERA},                                       \
        {"look-from", required_argument, 0, CLI_OPT_LOOK_FROM},                             \
        {"look-at", required_argument, 0, CLI_OPT_LOOK_AT},                                 \
        {"up", required_argument, 0, CLI_OPT_UP}, {"yfov", required_argument, 0, CLI_OPT_YFOV}, \
        {"auto-camera", no_argument, 0, CLI_OPT_AUTO_CAMERA},                               \
        {"size", required_argument, 0, CLI_OPT_SIZE},                                       \
        {"near", required_argument, 0, CLI_OPT_NEAR}, {"far", required_argument, 0, CLI_OPT_FAR}
#define CLI_CAMERA_HELP                                                                        \
    "camera: --camera NAME|INDEX | --look-from X,Y,Z --look-at X,Y,Z [--up X,Y,Z] [--yfov DEG]\n" \
    "        | --auto-camera;  --size WxH (640x360)  --near Z --far Z\n"

/* Handles one camera option; returns 1 if it was one, 0 if not, -1 (with
 * err set) when its value is bad. */
int cli_camera_option(int opt, const char *arg, scene_camera_desc *cam, ao_error *err);
/* getopt_long, with every flag spelled out in full (a prefix such as
 * "--pn" for "--png" is refused, not taken) and no message of getopt's
 * own: a '?' it returns is said by cli_unknown_flag(cmd), one line that
 * names the flag. Every subcommand parses its flags through it. */
int cli_getopt_long(int argc, char **argv, const char *shortopts, const struct option *opts);
int cli_unknown_flag(const char *cmd);
/* getopt_long for the rendering subcommands (short options -o FILE, -h):
 * takes the camera flags into cam itself and returns the next other option,
 * -1 at the end, or CLI_OPT_BAD with err set when a camera flag's value is
 * bad. Set optind = 1 before the first call. */
#define CLI_OPT_BAD (-2)
int cli_getopt(int argc, char **argv, const struct option *opts, scene_camera_desc *cam,
               ao_error *err);

/* Checks that --look-from and --look-at come together. */
int cli_camera_check(const scene_camera_desc *cam, ao_error *err);

/* Numbers with the flag named in errors. */
int cli_parse_double(const char *flag, const char *arg, double *out, ao_error *err);
int cli_parse_int(const char *flag, const char *arg, long lo, long hi, int *out, ao_error *err);
/* A seed: 0..RNG_SEED_MAX (rng.h), the range a sweep file takes. */
int cli_parse_seed(const char *flag, const char *arg, uint32_t *out, ao_error *err);

/* v by fmt into buf, or "n/a" where nothing was measured (never "nan"). */
const char *cli_number(char *buf, size_t size, const char *fmt, double v);
/* A comma-separated list of up to max doubles; returns the count or -1. */
int cli_parse_list(const char *flag, const char *arg, double *out, int max, ao_error *err);

/* A module's message about a camera field ("size: ...") as the flag that
 * sets it ("--size: ..."): modules name their fields, the CLI its flags. */
void cli_field_to_flag(ao_error *err);

/* Checks the outputs a command was given before it does any work: an EXR
 * path ending in .exr, PNG paths in .png, each in a folder that exists and
 * may be written (any may be NULL). */
int cli_check_outputs(const char *exr, const char *png, const char *png2, ao_error *err);

/* Loads the scene and resolves the camera, with the notice for a scene with
 * no camera. Returns NULL with err set. */
scene *cli_load_scene_camera(const char *path, const scene_load_desc *ld,
                             const scene_camera_desc *cd, camera *cam, ao_error *err);

/* Records in img's header (ssaoval.reproduce) the command that makes it
 * again: cmd, the scene, the camera and the resolved settings flags. */
struct image;
void cli_record_reproduce(struct image *img, const char *cmd, const char *scene_path);

/* A camera path's frames (scenes/README.md, "Camera paths"): reads the
 * path file, makes each frame's camera for the scene (size, near and far
 * from cd, which may give no other camera) and calls draw for it, which
 * writes the frame to out (DIR/frame-NNNN.exr); then DIR/frames.json, last:
 * the command, the scene, its hash, the size and the path, which is what
 * `ssaoval motion` joins two folders on. Returns the exit status, the
 * error said; a draw that says its own error itself sets only err->code
 * and leaves err->msg empty. */
typedef int (*cli_frame_fn)(void *ctx, int frame, const camera *cam, const char *out, ao_error *err);
int cli_path_frames(const char *cmd, const char *path_file, const scene *s, const char *scene_path,
                    const scene_camera_desc *cd, const char *dir, cli_frame_fn draw, void *ctx);
/* DIR/frame-NNNN.exr. */
void cli_frame_file(const char *dir, int k, char *out, size_t size);

/* Do two images measure the same thing? The scene files' hash and the
 * camera, each checked when both headers have it (images from other
 * engines carry none), and the test's radius among the reference's.
 * Returns 0, or -1 with err naming the key and both values. */
struct image;
int cli_same_provenance(const struct image *t, const char *tp, const struct image *r, const char *rp,
                        ao_error *err);

/* Subcommands. */
int cmd_scene_info(int argc, char **argv);
int cmd_preview(int argc, char **argv);
int cmd_reference(int argc, char **argv);
int cmd_render(int argc, char **argv);
int cmd_compare(int argc, char **argv);
int cmd_sweep(int argc, char **argv);
int cmd_report(int argc, char **argv);
int cmd_gate(int argc, char **argv);
int cmd_stability(int argc, char **argv);
int cmd_gl_info(int argc, char **argv);
int cmd_reproduce(int argc, char **argv);
int cmd_views(int argc, char **argv);
int cmd_motion(int argc, char **argv);
int cmd_tune(int argc, char **argv);

#endif
