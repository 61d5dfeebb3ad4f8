/* A whole results folder on arbitrary bytes: plan.json and results.json
 * (the input is the two texts, split at the first NUL byte), read by the
 * gate, the report's model and the plan comparison that resume, merge and
 * baseline use. Bad input must give one line naming what is wrong, never a
 * crash. */
#include <stdio.h>
#include <string.h>

#include "fuzz_util.h"
#include "gate.h"
#include "report_model.h"
#include "sweep.h"

static int bad_message(const ao_error *e)
{
    return !e->code || !e->msg[0] || strchr(e->msg, '\n') != NULL;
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
    return 0;
}
