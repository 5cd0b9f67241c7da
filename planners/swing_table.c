/* A swing's table for several feet in one call (planners/swing.py, swing_tables, for sample times
 * in order): per foot, sample and axis the position, velocity and acceleration of the swing, laid
 * out as the numpy path's array (foot, position / velocity / acceleration, xyz, sample).
 *
 * What depends on the sample times alone comes in precomputed by numpy (SwingTimes: the
 * smoothstep's three polynomials, the powers of the time into each half, the time past the end),
 * and so do the powers of the lengths (T^2, h^2, h^3 as Python computes them); what is left is
 * the numpy path's products and sums in its order, one operation at a time, so every value is
 * the same. Contracting a product and a sum into one fused multiply-add would round once instead
 * of twice: it is turned off for this file. */
#if defined(__clang__)
#pragma STDC FP_CONTRACT OFF
#elif defined(__GNUC__)
#pragma GCC optimize("fp-contract=off")
#endif

typedef struct {
    const double *b0, *b1, *b2;           /* the smoothstep and its two derivatives, per sample */
    const double *lift1, *lift2, *lift3;  /* (t, t^2, t^3) of the samples in the lift (the first `first_down`) */
    const double *lower1, *lower2, *lower3; /* the same of the lowering's samples, time from the apex */
    const double *late_s;                 /* time past the end of the samples from `first_late` on */
    long samples, first_down, last_before, first_late; /* before: samples < last_before */
    double T, T2, h2, h3;                 /* the swing's length, T^2, (T / 2)^2, (T / 2)^3 */
} wbc_swing_times;

/* The z of a cubic at rest at both ends, z0 to z1 over a half of length h (swing.py,
 * _cubic_rest_to_rest), at the samples whose powers are given, into pos, vel, acc. */
static void cubic(double z0, double z1, const wbc_swing_times *st, const double *s1, const double *s2,
                  const double *s3, long n, double *pos, double *vel, double *acc) {
    const double a2 = 3.0 * (z1 - z0) / st->h2, a3 = 2.0 * (z0 - z1) / st->h3;
    const double two_a2 = 2.0 * a2, three_a3 = 3.0 * a3, six_a3 = 6.0 * a3;
    for (long j = 0; j < n; ++j) {
        pos[j] = z0 + a2 * s2[j] + a3 * s3[j];
        vel[j] = two_a2 * s1[j] + three_a3 * s2[j];
        acc[j] = two_a2 + six_a3 * s1[j];
    }
}

/* starts, ends: k x 3 (row-major); out: k x 3 x 3 x samples. */
void wbc_swing_tables(const wbc_swing_times *st, const double *starts, const double *ends, long k, double height,
                      double descent_speed, double *out) {
    const long n = st->samples, down = st->first_down;
    for (long f = 0; f < k; ++f) {
        const double *s = starts + 3 * f, *e = ends + 3 * f;
        double *pos = out + f * 9 * n, *vel = pos + 3 * n, *acc = pos + 6 * n;
        for (int a = 0; a < 2; ++a) {
            const double d = e[a] - s[a];
            double *p = pos + a * n, *v = vel + a * n, *c = acc + a * n;
            for (long j = 0; j < n; ++j) {
                p[j] = s[a] + d * st->b0[j];
                v[j] = d * st->b1[j] / st->T;
                c[j] = d * st->b2[j] / st->T2;
            }
        }
        const double apex = (s[2] > e[2] ? s[2] : e[2]) + height;
        double *pz = pos + 2 * n, *vz = vel + 2 * n, *az = acc + 2 * n;
        cubic(s[2], apex, st, st->lift1, st->lift2, st->lift3, down, pz, vz, az);
        cubic(apex, e[2], st, st->lower1, st->lower2, st->lower3, n - down, pz + down, vz + down, az + down);
        for (int a = 0; a < 3; ++a)
            for (long j = 0; j < st->last_before; ++j) {
                pos[a * n + j] = s[a];
                vel[a * n + j] = 0.0;
                acc[a * n + j] = 0.0;
            }
        for (long j = st->first_late; j < n; ++j) {
            for (int a = 0; a < 3; ++a) {
                pos[a * n + j] = e[a];
                vel[a * n + j] = 0.0;
                acc[a * n + j] = 0.0;
            }
            pz[j] = e[2] - descent_speed * st->late_s[j - st->first_late];
            vz[j] = -descent_speed;
        }
    }
}
