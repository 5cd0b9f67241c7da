/* The simulator's state read in one call (benchmarks/episode/reader.py, SimReader.read): MuJoCo's
 * (qpos, qvel) into Pinocchio's (q, v), the feet's touchdown flags and the wall flag.
 *
 * q = qpos gathered (the free joint's quaternion reordered from w,x,y,z to x,y,z,w by the gather
 * indices); v = qvel gathered, its linear part rotated into the base frame (R^T v, R the base's
 * rotation), with MuJoCo's own mju_quat2Mat and mju_mulMatTVec3 (their addresses given), so every
 * value is the one the Python path computes. A foot touches down when one of its contact sensor's
 * slots has a normal within 45 degrees of vertical (|n_z| >= 0.7: an empty slot is zero); the wall
 * flag is any nonzero value of the wall's contact sensors.
 */
#include <math.h>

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
