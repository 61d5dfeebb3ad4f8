/* A whole results folder on arbitrary bytes: plan.json and results.json
 * (the input is the two texts, split at the first NUL byte), read by the
 * gate, the report's model and the plan comparison that resume, merge and
 * baseline use. Bad input must give one line naming what is wrong, never a
 * crash; and a folder the gate accepts must be refused once one of its
 * values is made impossible (mutate_values). */
#include <stdio.h>
#include <string.h>

#include "fuzz_util.h"
#include "jsonout.h"
#include "gate.h"
#include "report_model.h"
#include "sweep.h"

static int bad_message(const ao_error *e)
{
    return !e->code || !e->msg[0] || strchr(e->msg, '\n') != NULL;
}

/* Values, not bytes: a results set the gate accepts, with one value made
 * impossible (which, by the input's last byte), must be refused by the
 * gate and by the report's model, never passed. */
static void mutate_values(const char *dir, const char *gate_path, uint8_t pick)
{
    char path[1100];
    snprintf(path, sizeof path, "%s/results.json", dir);
    ao_error e = {0};
    cJSON *root = jsonout_read(path, FS_MAX_JSON, &e);
    cJSON *rows = cJSON_GetObjectItemCaseSensitive(root, "rows");
    int n = cJSON_GetArraySize(rows);
    if (!root || n < 1) {
        cJSON_Delete(root);
        return;
    }
    cJSON *row = cJSON_GetArrayItem(rows, (pick / 9) % n);
    cJSON *m = cJSON_GetObjectItemCaseSensitive(row, "metrics");
    cJSON *made = cJSON_GetObjectItemCaseSensitive(row, "made_for");
    switch (pick % 9) {
    case 8: /* a row another build, size or camera made */
        cJSON_DeleteItemFromObject(made, "size");
        cJSON_AddStringToObject(made, "size", "1x1");
        break;
    case 0: cJSON_DeleteItemFromObject(m, "rmse"), cJSON_AddNumberToObject(m, "rmse", -0.5); break;
    case 1: cJSON_DeleteItemFromObject(m, "ssim"), cJSON_AddNumberToObject(m, "ssim", 1.5); break;
    case 2:
        cJSON_DeleteItemFromObject(m, "valid_pixels");
        cJSON_AddNumberToObject(m, "valid_pixels", 10.5);
        break;
    case 3: cJSON_AddItemToArray(rows, cJSON_Duplicate(row, 1)); break;
    case 4:
        cJSON_DeleteItemFromObject(row, "id");
        cJSON_AddStringToObject(row, "id", "not-in-the-plan");
        break;
    case 5: cJSON_DeleteItemFromArray(rows, (pick / 9) % n); break;
    case 6:
        cJSON_DeleteItemFromObject(row, "fetches_per_pixel");
        cJSON_AddStringToObject(row, "fetches_per_pixel", "many");
        break;
    case 7:
        cJSON_DeleteItemFromObject(root, "points_missing");
        cJSON_AddNumberToObject(root, "points_missing", -5);
        break;
    }
    int written = jsonout_write(root, path, &e) == 0;
    cJSON_Delete(root);
    if (!written)
        return;
    ao_error e1 = {0};
    gate_result r = {0};
    gate_desc d = {0};
    if (gate_run(gate_path, dir, &d, &r, &e1) >= 0)
        __builtin_trap(); /* an impossible value passed the gate */
    gate_result_free(&r);
    ao_error e2 = {0};
    report_model *rm = report_model_load(dir, &e2);
    if (rm)
        __builtin_trap(); /* and reached a report */
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const uint8_t *nul = memchr(data, 0, size);
    size_t plan_size = nul ? (size_t)(nul - data) : size;
    const char *plan = fuzz_write_input(data, plan_size, "plan.json");
    fuzz_write_input(nul ? nul + 1 : data, nul ? size - plan_size - 1 : 0, "results.json");
    static const char gate_text[] =
        "{\"gates\": [{\"max\": {\"rmse\": 1, \"frame_seconds\": 10}, \"min\": {\"ssim\": 0}}]}";
    const char *gate_path = fuzz_write_input((const uint8_t *)gate_text, sizeof gate_text - 1,
                                             "gate.json");
    char dir[1024];
    snprintf(dir, sizeof dir, "%.*s", (int)(strrchr(plan, '/') - plan), plan);

    ao_error e = {0};
    gate_result r = {0};
    gate_desc d = {0};
    int rc = gate_run(gate_path, dir, &d, &r, &e);
    if (rc < 0 && bad_message(&e))
        __builtin_trap();
    gate_result_free(&r);
    int accepted = rc >= 0;

    ao_error e2 = {0};
    report_model *m = report_model_load(dir, &e2);
    if (!m && bad_message(&e2))
        __builtin_trap();
    report_model_destroy(m);

    ao_error e3 = {0};
    sweep_plan *p = sweep_load_plan(dir, &e3);
    if (!p && bad_message(&e3))
        __builtin_trap();
    char what[700];
    if (p && sweep_plan_joinable(p, p, SWEEP_JOIN_SAME, what, sizeof what) != 0)
        __builtin_trap(); /* a plan always joins itself */
    sweep_plan_destroy(p);
    if (accepted && size > 0)
        mutate_values(dir, gate_path, (uint8_t)(data[size - 1] + size)); /* the size too: a
                                                                          * seed picks by padding */
    return 0;
}
