/* The whole-body QP solved by DAQP in its least-distance form, with the Hessian's block structure.
 *
 *   min 1/2 z'Hz + g'z   s.t.  lbz <= z <= ubz,  lba <= A z <= uba
 *
 * DAQP solves a QP by turning it into a least-distance problem (LDP): with H = R'R (R upper
 * triangular) and u = R z + v, v = R^-T g, the QP is min 1/2 |u|^2 s.t. the rows M = A R^-1 and the
 * bounds' rows R^-1 (shifted by M v). Its own set-up does this densely (a Cholesky factor, its
 * inverse and M = A R^-1 at full size) every time H changes, which here is every tick. The QP's
 * H is block diagonal (the accelerations' block and the forces' block, no cross terms), and R,
 * R^-1 keep that structure, so this file forms R^-1 block by block and M from A's nonzeros only,
 * and hands DAQP the LDP itself (H = NULL, f = NULL: DAQP then factors nothing).
 *
 * Layout: H is n x n, A is m x n column-major (CasADi's buffers), the bounds as given (|b| >= 1e20
 * is no bound). The blocks are given as block_end[j]: one past the last variable of j's block;
 * H must have no nonzero across blocks (checked where the blocks are derived, in Python).
 *
 * One problem is a `wbc_ldp` handle; wbc_ldp_solve writes x (the primal solution), and info[]:
 * [0] the largest violation of x against the original bounds and rows, [1] DAQP's exit flag
 * (1 optimal; < 0 a failure; -9 H not positive definite in a block), [2] DAQP's iterations,
 * [3] the wall time of this call in seconds. Returns 0 when DAQP reports an optimum.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <daqp/api.h>

#define NO_BOUND 1e20
#define LDP_INF 1e30

typedef struct {
    int n, m;
    int *block_end; /* per variable: one past the last variable of its block */
    /* the problem's buffers (owned by the caller) */
    const double *H, *g, *A, *lba, *uba, *lbz, *ubz;
    double *x, *info;
    DAQPSettings settings;
    /* work */
    double *R, *Ri, *v, *M, *dl, *du, *u, *lam, *Az;
    int *sense, *source;
} wbc_ldp;

static double seconds(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

wbc_ldp *wbc_ldp_new(int n, int m, const int *block_end, const double *H, const double *g, const double *A,
                     const double *lba, const double *uba, const double *lbz, const double *ubz, double *x, double *info,
                     double primal_tol, int iter_limit) {
    wbc_ldp *p = calloc(1, sizeof(wbc_ldp));
    if (!p) return NULL;
    p->n = n;
    p->m = m;
    p->block_end = malloc(sizeof(int) * n);
    memcpy(p->block_end, block_end, sizeof(int) * n);
    p->H = H; p->g = g; p->A = A; p->lba = lba; p->uba = uba; p->lbz = lbz; p->ubz = ubz;
    p->x = x; p->info = info;
    daqp_default_settings(&p->settings);
    if (primal_tol > 0) p->settings.primal_tol = primal_tol;
    p->settings.iter_limit = iter_limit;
    int rows = n + m;
    p->R = calloc((size_t)n * n, sizeof(double));
    p->Ri = calloc((size_t)n * n, sizeof(double));
    p->v = calloc(n, sizeof(double));
    p->u = calloc(n + 1, sizeof(double));
    p->M = calloc((size_t)rows * n, sizeof(double));
    p->dl = calloc(rows, sizeof(double));
    p->du = calloc(rows, sizeof(double));
    p->lam = calloc(rows + 1, sizeof(double));
    p->Az = calloc(m > 0 ? m : 1, sizeof(double));
    p->sense = calloc(rows, sizeof(int));
    p->source = calloc(rows, sizeof(int));
    return p;
}

void wbc_ldp_free(wbc_ldp *p) {
    if (!p) return;
    free(p->block_end); free(p->R); free(p->Ri); free(p->v); free(p->u); free(p->M);
    free(p->dl); free(p->du); free(p->lam); free(p->Az); free(p->sense); free(p->source);
    free(p);
}

/* R (H = R'R) and R^-1 of each diagonal block, upper triangular, row-major n x n; every inner loop
 * runs along a row (contiguous). */
static int factor_blocks(wbc_ldp *p) {
    const int n = p->n;
    double *R = p->R, *Ri = p->Ri;
    for (int j = 0; j < n; ++j) /* the upper triangle of each block */
        memcpy(R + (size_t)j * n + j, p->H + (size_t)j * n + j, sizeof(double) * (p->block_end[j] - j));
    for (int j = 0; j < n; ++j) { /* right-looking: row j of R, then its update of the rows below */
        const int e = p->block_end[j];
        double *rj = R + (size_t)j * n;
        if (!(rj[j] > 0.0)) return -9;
        const double d = sqrt(rj[j]), inv = 1.0 / d;
        rj[j] = d;
        for (int k = j + 1; k < e; ++k) rj[k] *= inv;
        for (int i = j + 1; i < e; ++i) {
            const double r = rj[i];
            double *ri = R + (size_t)i * n;
            for (int k = i; k < e; ++k) ri[k] -= r * rj[k];
        }
    }
    for (int i = n - 1; i >= 0; --i) { /* row i of R^-1 from the rows below it: R Ri = I */
        const int e = p->block_end[i];
        const double *ri = R + (size_t)i * n;
        double *out = Ri + (size_t)i * n;
        for (int k = i; k < e; ++k) out[k] = 0.0;
        out[i] = 1.0;
        for (int l = i + 1; l < e; ++l) {
            const double r = ri[l];
            const double *rl = Ri + (size_t)l * n;
            for (int k = l; k < e; ++k) out[k] -= r * rl[k];
        }
        const double inv = 1.0 / ri[i];
        for (int k = i; k < e; ++k) out[k] *= inv;
    }
    return 0;
}

static void add_row(wbc_ldp *p, int r, double lo, double hi, double shift, int source) {
    p->dl[r] = lo <= -NO_BOUND ? -LDP_INF : lo + shift;
    p->du[r] = hi >= NO_BOUND ? LDP_INF : hi + shift;
    p->sense[r] = lo == hi ? 5 : 0; /* an equality: active and immutable */
    p->source[r] = source;
}

/* The LDP's rows: the bounds' rows of R^-1, then A R^-1 from A's nonzeros; returns their count. */
static int form_rows(wbc_ldp *p) {
    const int n = p->n, m = p->m;
    const double *Ri = p->Ri;
    memset(p->v, 0, sizeof(double) * n); /* v = R^-T g, by rows of R^-1 */
    for (int i = 0; i < n; ++i) {
        const double gi = p->g[i];
        const double *r = Ri + (size_t)i * n;
        for (int k = i; k < p->block_end[i]; ++k) p->v[k] += gi * r[k];
    }
    int r = 0;
    for (int j = 0; j < n; ++j) {
        if (p->lbz[j] <= -NO_BOUND && p->ubz[j] >= NO_BOUND) continue;
        double *row = p->M + (size_t)r * n, shift = 0.0;
        memset(row, 0, sizeof(double) * n);
        for (int k = j; k < p->block_end[j]; ++k) {
            row[k] = Ri[j * n + k];
            shift += row[k] * p->v[k];
        }
        add_row(p, r++, p->lbz[j], p->ubz[j], shift, j);
    }
    for (int i = 0; i < m; ++i) {
        if (p->lba[i] <= -NO_BOUND && p->uba[i] >= NO_BOUND) continue;
        double *row = p->M + (size_t)r * n, shift = 0.0;
        memset(row, 0, sizeof(double) * n);
        for (int j = 0; j < n; ++j) {
            const double a = p->A[(size_t)j * m + i];
            if (a == 0.0) continue;
            const double *rij = Ri + (size_t)j * n;
            for (int k = j; k < p->block_end[j]; ++k) row[k] += a * rij[k];
        }
        for (int k = 0; k < n; ++k) shift += row[k] * p->v[k];
        add_row(p, r++, p->lba[i], p->uba[i], shift, n + i);
    }
    return r;
}

static double violation(const wbc_ldp *p) {
    const int n = p->n, m = p->m;
    const double *x = p->x;
    double worst = -INFINITY;
    for (int j = 0; j < n; ++j) worst = fmax(worst, fmax(p->lbz[j] - x[j], x[j] - p->ubz[j]));
    for (int i = 0; i < m; ++i) p->Az[i] = 0.0;
    for (int j = 0; j < n; ++j) {
        const double xj = x[j];
        if (xj == 0.0) continue;
        const double *col = p->A + (size_t)j * m;
        for (int i = 0; i < m; ++i) p->Az[i] += col[i] * xj;
    }
    for (int i = 0; i < m; ++i) worst = fmax(worst, fmax(p->lba[i] - p->Az[i], p->Az[i] - p->uba[i]));
    return worst;
}

int wbc_ldp_solve(wbc_ldp *p) {
    const double t0 = seconds();
    const int n = p->n;
    double *info = p->info;
    info[1] = -9.0;
    info[2] = 0.0;
    if (factor_blocks(p) != 0) {
        info[0] = INFINITY;
        info[3] = seconds() - t0;
        return 1;
    }
    const int rows = form_rows(p);
    DAQPProblem qp = {n, rows, 0, NULL, NULL, p->M, p->du, p->dl, p->sense};
    DAQPWorkspace work;
    memset(&work, 0, sizeof(work));
    work.settings = &p->settings;
    DAQPResult res;
    memset(&res, 0, sizeof(res));
    res.x = p->u;
    res.lam = p->lam;
    double setup_time = 0.0;
    int flag = setup_daqp(&qp, &work, &setup_time);
    if (flag >= 0) {
        daqp_solve(&res, &work);
        flag = res.exitflag;
    }
    work.settings = NULL; /* ours: DAQP frees only what it allocated */
    free_daqp_workspace(&work);
    free_daqp_ldp(&work);
    info[1] = (double)flag;
    info[2] = (double)res.iter;
    if (flag != EXIT_OPTIMAL) {
        info[0] = INFINITY;
        info[3] = seconds() - t0;
        return 1;
    }
    for (int k = 0; k < n; ++k) p->u[k] -= p->v[k]; /* z = R^-1 (u - v) */
    for (int i = 0; i < n; ++i) {
        double t = 0.0;
        for (int k = i; k < p->block_end[i]; ++k) t += p->Ri[i * n + k] * p->u[k];
        p->x[i] = t;
    }
    info[0] = violation(p);
    info[3] = seconds() - t0;
    return 0;
}

/* The controller's tick in one call: the QP's data (the generated QP function), the structured
 * solve, and, when DAQP reports an optimum within `tol` of the rows and bounds, the solution
 * applied: x = the solution, the generated post function (torques, forces, the observer's next
 * integral; paper IV-C.4) evaluated at it, its outputs copied to the applied arrays and the
 * observer's integral to its parameter. The generated functions are called by their C entry points
 * (CasADi's calling convention) over the buffers the Python side bound. Returns 0 applied,
 * 1 solved but the violation is above `tol` (the caller judges it against the QP's scale and
 * applies it), 2 not solved. */
typedef int (*wbc_generated)(const double **arg, double **res, long long *iw, double *w, int mem);

typedef struct {
    wbc_generated f;
    const double **arg;
    double **res;
    long long *iw;
    double *w;
} wbc_function;

typedef struct {
    wbc_ldp *ldp;
    wbc_function qp, post;
    double *x;              /* the post function's solution input */
    const double *x_new;    /* the solve's output */
    double *applied;        /* the applied outputs, laid out as the post function's */
    const double *computed; /* the post function's outputs */
    int n_applied;
    double *obs_int;        /* the observer's integral (parameter), or NULL */
    const double *obs_next; /* its next value among the post function's outputs */
    int n_obs;
} wbc_tick;

static wbc_function function_of(void *f, void **pointers) {
    wbc_function out = {(wbc_generated)f, (const double **)pointers[0], (double **)pointers[1],
                        (long long *)pointers[2], (double *)pointers[3]};
    return out;
}

wbc_tick *wbc_tick_new(wbc_ldp *ldp, void *qp, void **qp_pointers, void *post, void **post_pointers, double *x,
                       int n_applied, double *applied, const double *computed, int n_obs, double *obs_int,
                       const double *obs_next) {
    wbc_tick *t = calloc(1, sizeof(wbc_tick));
    if (!t) return NULL;
    t->ldp = ldp;
    t->qp = function_of(qp, qp_pointers);
    t->post = function_of(post, post_pointers);
    t->x = x;
    t->x_new = ldp->x;
    t->n_applied = n_applied;
    t->applied = applied;
    t->computed = computed;
    t->n_obs = n_obs;
    t->obs_int = obs_int;
    t->obs_next = obs_next;
    return t;
}

void wbc_tick_free(wbc_tick *t) { free(t); }

int wbc_tick_step(wbc_tick *t, double tol) {
    t->qp.f(t->qp.arg, t->qp.res, t->qp.iw, t->qp.w, 0);
    if (wbc_ldp_solve(t->ldp) != 0) return 2;
    if (!(t->ldp->info[0] <= tol)) return 1;
    memcpy(t->x, t->x_new, sizeof(double) * t->ldp->n);
    t->post.f(t->post.arg, t->post.res, t->post.iw, t->post.w, 0);
    memcpy(t->applied, t->computed, sizeof(double) * t->n_applied);
    if (t->n_obs) memcpy(t->obs_int, t->obs_next, sizeof(double) * t->n_obs);
    return 0;
}
