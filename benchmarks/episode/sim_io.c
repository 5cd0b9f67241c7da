/* The simulator's side of a control tick in one call each: the state read (benchmarks/episode/
 * reader.py, SimReader.read) and the step between two ticks (benchmarks/episode/stepper.py,
 * SimStepper), so that a tick crosses from Python into C once for the simulator, not a dozen times;
 * the step's call also copies the run log's rows of the tick and tests each state for the stop
 * rule's events (stop.py).
 *
 * wbc_read_state: MuJoCo's (qpos, qvel) into Pinocchio's (q, v), the feet's touchdown flags and the
 * wall flag.
 *
 * q = qpos gathered (the free joint's quaternion reordered from w,x,y,z to x,y,z,w by the gather
 * indices); v = qvel gathered, its linear part rotated into the base frame (R^T v, R the base's
 * rotation), with MuJoCo's own mju_quat2Mat and mju_mulMatTVec3 (their addresses given), so every
 * value is the one the Python path computes. A foot touches down when one of its contact sensor's
 * slots has a normal within 45 degrees of vertical (|n_z| >= 0.7: an empty slot is zero); the wall
 * flag is any nonzero value of the wall's contact sensors.
 */
#define _POSIX_C_SOURCE 199309L /* clock_gettime */
#include <math.h>
#include <setjmp.h>
#include <string.h>
#include <time.h>

typedef void (*quat2mat_fn)(double *res, const double *quat);
typedef void (*mulmattvec3_fn)(double *res, const double *mat, const double *vec);

typedef struct {
    const double *qpos, *qvel, *sensordata;
    double *q, *v;
    unsigned char *contact;
    const long *gather_q, *gather_v, *quat;
    long nq, nv;
    long touch_start, feet, slots, slot_size, normal_z; /* slot s of foot f: touch_start + (f * slots + s) * slot_size */
    long wall_start, wall_size;
    quat2mat_fn quat2mat;
    mulmattvec3_fn mulmattvec3;
} wbc_reader;

int wbc_read_state(const wbc_reader *r) {
    for (long i = 0; i < r->nq; ++i) r->q[i] = r->qpos[r->gather_q[i]];
    for (long i = 0; i < r->nv; ++i) r->v[i] = r->qvel[r->gather_v[i]];
    double quat[4], R[9], lin[3];
    for (int k = 0; k < 4; ++k) quat[k] = r->qpos[r->quat[k]];
    r->quat2mat(R, quat);
    r->mulmattvec3(lin, R, r->v);
    for (int k = 0; k < 3; ++k) r->v[k] = lin[k];
    for (long f = 0; f < r->feet; ++f) {
        unsigned char down = 0;
        for (long s = 0; s < r->slots; ++s)
            if (fabs(r->sensordata[r->touch_start + (f * r->slots + s) * r->slot_size + r->normal_z]) >= 0.7) down = 1;
        r->contact[f] = down;
    }
    int wall = 0;
    for (long i = 0; i < r->wall_size; ++i)
        if (r->sensordata[r->wall_start + i] != 0.0) wall = 1;
    return wall;
}

/* wbc_advance: the run log's rows of the tick's own arrays when they are bound (row i of each
 * "control" copy: the measured state, the references, the controller's output, which the step
 * does not change), the rest of MuJoCo's step from the actuation the tick wrote (mj_step2, then
 * mj_step for the remaining substeps), the run log's rows of that step (row i of each "after"
 * copy), then wbc_prepare of the next tick: mj_step1 (kinematics and contact detection of the new
 * state), the state read and the log's rows of that state (row i + 1 of each "before" copy, if
 * the log has it). MuJoCo's functions are given as addresses (those the Python bindings call), so
 * every value is the one the Python path computes, in the same order. The three parts are timed
 * (step_s, step1_s, read_s: the tick's read is part of its latency, the others are measured for
 * the loop's breakdown).
 *
 * A MuJoCo error inside the call (mju_error: MuJoCo reports a full arena or an unstable state as
 * warnings, so an error is a broken model or a bug) comes back as it does through the bindings:
 * the legacy error hook (mju_user_error, given by address) is set for the call to one that jumps
 * back here, the call returns -1 with MuJoCo's message in `error`, and the hook is put back. */
typedef void (*mj_step_fn)(const void *model, void *data);
typedef void (*mj_error_fn)(const char *message);

typedef struct {
    const char *src;
    char *dst; /* row i of a log array: dst + i * n */
    long n;    /* bytes */
} wbc_row_copy;

#define WBC_ERROR_SIZE 1024

/* The stop rule's events of one state (benchmarks/episode/stop.py, stop_events; the bits of
 * STOP_EVENTS' order: 1 drop, 2 fall, 4 wall contact), from the values the log's state row copies:
 * the object's CoM in the tray contact frame (R_tray' (p_obj - p_tray), summed as numpy's einsum
 * sums it), the base's height and tilt (acos of the body z axis' world z component, clipped), the
 * wall flag. */
typedef struct {
    unsigned char *events;            /* out: row i's bits (one byte a row) */
    const double *tray_pos, *tray_mat; /* the tray contact site's position and rotation (row-major) in MjData */
    long obj_qpos, base_qpos;         /* the object's and the base's free joint in qpos */
    double tray_half_side, side;      /* a drop: |x| or |y| beyond the tray's half side, z below 0 or above a side */
    double min_height, max_tilt;      /* a fall: the base below min_height (m) or tilted more than max_tilt (rad) */
} wbc_stop_test;

static unsigned char stop_bits(const wbc_stop_test *t, const double *qpos, long wall) {
    const double *o = qpos + t->obj_qpos, *p = t->tray_pos, *R = t->tray_mat, *b = qpos + t->base_qpos;
    double d[3] = {o[0] - p[0], o[1] - p[1], o[2] - p[2]}, rel[3];
    for (int i = 0; i < 3; ++i) rel[i] = R[i] * d[0] + R[3 + i] * d[1] + R[6 + i] * d[2];
    double c = 1.0 - 2.0 * (b[4] * b[4] + b[5] * b[5]);
    double tilt = acos(c < -1.0 ? -1.0 : c > 1.0 ? 1.0 : c);
    unsigned char bits = 0;
    if (fabs(rel[0]) > t->tray_half_side || fabs(rel[1]) > t->tray_half_side || rel[2] < 0.0 || rel[2] > t->side) bits |= 1;
    if (b[2] < t->min_height || tilt > t->max_tilt) bits |= 2;
    if (wall) bits |= 4;
    return bits;
}

typedef struct {
    wbc_reader reader;
    const void *model;
    void *data;
    mj_step_fn step1, step2, step;
    long substeps;
    const wbc_row_copy *before, *after, *control;
    long n_before, n_after, n_control, rows;
    double step_s, step1_s, read_s; /* out: the last step's (mj_step2 and the substeps), mj_step1's, the read's durations (s) */
    long wall;                       /* out: the last read's wall flag */
    mj_error_fn *user_error;         /* MuJoCo's mju_user_error */
    char error[WBC_ERROR_SIZE];      /* out: MuJoCo's message when a call returns -1 */
    wbc_stop_test stop;              /* the stop rule's events of each state row (stop.events NULL: none) */
} wbc_stepper;

static _Thread_local jmp_buf mujoco_error_jump;
static _Thread_local char mujoco_error_text[WBC_ERROR_SIZE];

static void on_mujoco_error(const char *message) {
    strncpy(mujoco_error_text, message, WBC_ERROR_SIZE - 1);
    mujoco_error_text[WBC_ERROR_SIZE - 1] = '\0';
    longjmp(mujoco_error_jump, 1);
}

static double monotonic_s(void) { /* the clock of Python's time.perf_counter on Linux */
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void copy_rows(const wbc_row_copy *c, long count, long i) {
    for (long k = 0; k < count; ++k) memcpy(c[k].dst + i * c[k].n, c[k].src, (size_t)c[k].n);
}

static void prepare(wbc_stepper *s, long i) {
    double t0 = monotonic_s();
    s->step1(s->model, s->data);
    double t1 = monotonic_s();
    s->wall = wbc_read_state(&s->reader);
    double t2 = monotonic_s();
    s->step1_s = t1 - t0;
    s->read_s = t2 - t1;
    if (i < s->rows) {
        copy_rows(s->before, s->n_before, i);
        if (s->stop.events) s->stop.events[i] = stop_bits(&s->stop, s->reader.qpos, s->wall);
    }
}

static void advance(wbc_stepper *s, long i) {
    copy_rows(s->control, s->n_control, i);
    double t0 = monotonic_s();
    s->step2(s->model, s->data);
    for (long k = 1; k < s->substeps; ++k) s->step(s->model, s->data);
    s->step_s = monotonic_s() - t0;
    copy_rows(s->after, s->n_after, i);
    prepare(s, i + 1);
}

static int guarded(void (*body)(wbc_stepper *, long), wbc_stepper *s, long i) {
    mj_error_fn previous = *s->user_error;
    *s->user_error = on_mujoco_error;
    if (setjmp(mujoco_error_jump) != 0) {
        *s->user_error = previous;
        memcpy(s->error, mujoco_error_text, WBC_ERROR_SIZE);
        return -1;
    }
    body(s, i);
    *s->user_error = previous;
    return 0;
}

int wbc_prepare(wbc_stepper *s, long i) { return guarded(prepare, s, i); }

int wbc_advance(wbc_stepper *s, long i) { return guarded(advance, s, i); }
