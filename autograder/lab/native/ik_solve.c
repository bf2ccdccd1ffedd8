/* One IK solve in one call: Gauss-Newton or Levenberg-Marquardt with the
 * limits, the assignment's line search and projection, and several starts.
 *
 * The same algorithm, step for step, as autograder/lab/solvers.py (gauss_newton,
 * levenberg_marquardt, free_angles, bounded_step, projected_gradient_norm)
 * with reference.line_search; tests/lab/test_native_ik.py checks the iterates
 * against it. Read that Python first: this file adds nothing to the method,
 * it only runs it without the interpreter (autograder/lab/native/__init__.py
 * explains why and how it is built and loaded).
 *
 * Conventions (kinlib/conventions.py): angles in degrees, R = Rx(t3) Rz(t2)
 * Rx(t1); T_i = T_parent rest_T_i R(xzx_i) rest_T_i^-1; the tip of bone b is
 * T_b rest_T_b (length_b, 0, 0, 1); the angle vector stacks [t11 t12 t13 t21 ...].
 *
 * The skeleton comes as arrays, generic over any tree:
 *   order[m]   bone indices, parents before children
 *   parent[m]  parent index or -1
 *   rest[m*16] rest_T, row-major 4x4 (rigid)
 *   length[m], lower[3m], upper[3m]   (lower -INFINITY / upper INFINITY: no limit)
 *   effector[k] the bones whose tips go to targets[3k]
 *
 * Nothing here trusts the contents of these arrays: ik_solve checks every index
 * (order a permutation, each parent -1 or a bone earlier in order, effectors in
 * 0..m-1), every number it reads (finite rest frames, lengths, targets and starts;
 * limits not NaN, lower <= upper, lower < INFINITY, upper > -INFINITY) and the sizes
 * before it reads anything through them, and returns a status (negative) instead.
 * Their sizes it cannot check: the caller passes arrays of the sizes m and k say.
 *
 * A long solve stops: the loops that can take long (the QR and SVD of big
 * Jacobians, the iterations) count their work and, about every millisecond of it,
 * look at the clock (time_limit) and, through Python's hooks (PythonHooks), let other
 * Python threads run and ask Python whether Ctrl-C was pressed. Either ends the
 * solve with the best angles so far and a positive status.
 *
 * Transforms are kept as 3x4 row-major affine matrices (the last row of a
 * rigid 4x4 is 0 0 0 1).
 *
 * The least-squares steps give numpy.linalg.lstsq's answers to rounding,
 * starting from the Householder QR (with column pivoting) of the free
 * columns of J or of their transpose:
 * - Gauss-Newton, the least-norm step: the singular value decomposition
 *   (one-sided Jacobi on R^T) with lstsq's cutoff (singular values at or
 *   below eps * max(rows, columns) * the largest count as zero);
 * - Levenberg-Marquardt, min ||J dz + r||^2 + damping ||dz||^2, which lstsq
 *   solves on the stacked matrix [J; sqrt(damping) I]: the QR of the small
 *   [R; sqrt(damping) I] (damped_by_qr), the SVD only if the damping is so
 *   small that lstsq's cutoff could apply.
 *
 * Deterministic: no threads, no randomness (random starts come from the
 * caller), compiled without -ffast-math and with -ffp-contract=off.
 */
#define _POSIX_C_SOURCE 199309L   /* clock_gettime */
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define DEGREE (3.14159265358979323846 / 180.0)

enum { GAUSS_NEWTON = 0, LEVENBERG_MARQUARDT = 1 };
enum { INFO_RECORDED, INFO_STARTS_RUN, INFO_BEST_START, INFO_ITERATIONS, INFO_EVALUATIONS,
       INFO_FAULT, INFO_SIZE };

/* What ik_solve returns. Positive: stopped early, info and z_out hold the best so far;
 * negative: nothing solved, info[INFO_FAULT] the index at fault (bone, effector, angle,
 * start or order position; -1 when none applies). autograder/lab/native/checks.py
 * turns each into an error message. */
enum {
    SOLVED = 0,
    STOPPED_AT_TIME_LIMIT = 1,    /* time_limit seconds passed */
    INTERRUPTED = 2,              /* Python's check_signals raised (Ctrl-C): the exception is set */
    NO_MEMORY = -1,
    BAD_STALL_WINDOW = -2,        /* not in 0..STALL_WINDOW_MAX */
    TARGET_NOT_FINITE = -3,       /* fault: the number's index in targets */
    START_NOT_FINITE = -4,        /* fault: the start */
    BAD_ARGUMENT = -5,            /* m, k, method, iterations, starts, max_halvings, capacity,
                                     time_limit out of range, a needed pointer NULL, or the
                                     workspace above MAX_WORKSPACE_DOUBLES */
    BAD_ORDER = -6,               /* order is not a permutation of 0..m-1; fault: the position */
    BAD_PARENT = -7,              /* a parent not -1 nor a bone earlier in order; fault: the bone */
    BAD_EFFECTOR = -8,            /* fault: the effector */
    REST_OR_LENGTH_NOT_FINITE = -9,   /* fault: the bone */
    BAD_LIMITS = -10,             /* fault: the angle */
    ENERGY_NOT_FINITE = -11       /* E at a start overflows (targets or rig too large); fault: the start */
};

/* The largest workspace ik_solve allocates (2^25 doubles, 256 MiB: 400 bones and 2,000
 * effectors need 15 million): bigger problems get BAD_ARGUMENT instead of an allocation
 * the machine cannot give. */
#define MAX_WORKSPACE_DOUBLES (1L << 25)
#define MAX_HALVINGS_LIMIT 1100           /* sigma = 2^-h is 0 beyond h = 1074 anyway */

/* Python's hooks (all NULL outside Python): release_gil = PyEval_SaveThread, take_gil =
 * PyEval_RestoreThread, check_signals = PyErr_CheckSignals. With them, ik_solve (loaded
 * with ctypes.PyDLL, so called with the GIL held) releases the GIL while it computes, as
 * ctypes.CDLL would, and takes it back for a moment at each poll to run Python's signal
 * handlers: Ctrl-C raises KeyboardInterrupt there (in the main thread; other threads get
 * no signals), and ik_solve returns INTERRUPTED with the GIL held and the exception set,
 * which ctypes then raises. */
typedef struct {
    void *(*release_gil)(void);
    void (*take_gil)(void *);
    int (*check_signals)(void);
} PythonHooks;

/* About a millisecond of work between polls (a unit is about a multiply-add, or a tenth of
 * a strided read; the loops add what they did). The lecture page's solves (the hand's drag:
 * 5 iterations, ~10^5 units) end before the first poll, so polling costs them nothing. */
#define POLL_WORK (1L << 20)

typedef struct {
    long work;                   /* units since the last poll */
    int status;                  /* SOLVED until STOPPED_AT_TIME_LIMIT or INTERRUPTED */
    double time_limit;           /* seconds since begin; INFINITY: none */
    struct timespec begin;
    PythonHooks hooks;
    void *thread_state;          /* release_gil's result while the GIL is released */
} Watch;

static double seconds_since(const struct timespec *begin) {
    struct timespec now;
    clock_gettime(CLOCK_MONOTONIC, &now);
    return (double)(now.tv_sec - begin->tv_sec) + 1e-9 * (double)(now.tv_nsec - begin->tv_nsec);
}

/* The poll: look at the clock, ask Python about signals. True once the solve is to stop. */
static int poll_watch(Watch *watch) {
    watch->work = 0;
    if (watch->status == SOLVED && watch->hooks.check_signals) {
        watch->hooks.take_gil(watch->thread_state);
        int raised = watch->hooks.check_signals() != 0;
        watch->thread_state = watch->hooks.release_gil();
        if (raised) watch->status = INTERRUPTED;
    }
    if (watch->status == SOLVED && seconds_since(&watch->begin) > watch->time_limit)
        watch->status = STOPPED_AT_TIME_LIMIT;
    return watch->status != SOLVED;
}

/* Count `work` units, poll at each POLL_WORK. True once the solve is to stop (and from then on).
 * Called in inner loops: inline, an addition and a comparison until the poll. */
static inline int stopped(Watch *watch, long work) {
    watch->work += work;
    return watch->work >= POLL_WORK ? poll_watch(watch) : watch->status != SOLVED;
}

typedef struct {
    int m, k, n, rows;              /* bones, effectors, angles (3m), residuals (3k) */
    const int *order, *parent, *effector;
    const double *rest, *length, *lower, *upper, *targets;
    double *rest_inverse;           /* m x 12 */
    double *pivot_frame;            /* m x 12: T_parent rest_T (the joint's frame before its rotation) */
    double *pose;                   /* m x 12: T_i */
    double *tips;                   /* rows */
    long evaluations;
    Watch *watch;
} Rig;

/* ---- small affine algebra (3x4 row-major) ---- */

static void affine_from_4x4(const double *T, double *A) { memcpy(A, T, 12 * sizeof(double)); }

static void affine_product(const double *A, const double *B, double *C) {
    /* C = A B with the implied last row 0 0 0 1 */
    for (int i = 0; i < 3; i++) {
        for (int j = 0; j < 4; j++) {
            double s = A[4 * i] * B[j] + A[4 * i + 1] * B[4 + j] + A[4 * i + 2] * B[8 + j];
            if (j == 3) s += A[4 * i + 3];
            C[4 * i + j] = s;
        }
    }
}

static void rigid_inverse(const double *T, double *inverse) {
    /* [R t] -> [R^T, -R^T t], as reference.forward_kinematics.rigid_inverse */
    for (int i = 0; i < 3; i++) {
        for (int j = 0; j < 3; j++) inverse[4 * i + j] = T[4 * j + i];
        inverse[4 * i + 3] = -(T[i] * T[3] + T[4 + i] * T[7] + T[8 + i] * T[11]);
    }
}

static void euler_xzx(const double *xzx, double *E) {
    /* R = Rx(t3) Rz(t2) Rx(t1), no translation */
    double c1 = cos(xzx[0] * DEGREE), s1 = sin(xzx[0] * DEGREE);
    double c2 = cos(xzx[1] * DEGREE), s2 = sin(xzx[1] * DEGREE);
    double c3 = cos(xzx[2] * DEGREE), s3 = sin(xzx[2] * DEGREE);
    /* Rz(t2) Rx(t1) */
    double a[9] = {c2, -s2 * c1, s2 * s1,
                   s2, c2 * c1, -c2 * s1,
                   0, s1, c1};
    /* Rx(t3) a */
    double r[9] = {a[0], a[1], a[2],
                   c3 * a[3] - s3 * a[6], c3 * a[4] - s3 * a[7], c3 * a[5] - s3 * a[8],
                   s3 * a[3] + c3 * a[6], s3 * a[4] + c3 * a[7], s3 * a[5] + c3 * a[8]};
    for (int i = 0; i < 3; i++) {
        for (int j = 0; j < 3; j++) E[4 * i + j] = r[3 * i + j];
        E[4 * i + 3] = 0.0;
    }
}

/* ---- forward kinematics, tips, Jacobian ---- */

static void forward_kinematics(Rig *rig, const double *A) {
    double E[12], PE[12];
    for (int o = 0; o < rig->m; o++) {
        int i = rig->order[o], p = rig->parent[i];
        double rest[12];
        affine_from_4x4(rig->rest + 16 * i, rest);
        double *P = rig->pivot_frame + 12 * i;
        if (p < 0) memcpy(P, rest, sizeof rest);
        else affine_product(rig->pose + 12 * p, rest, P);
        euler_xzx(A + 3 * i, E);
        affine_product(P, E, PE);
        affine_product(PE, rig->rest_inverse + 12 * i, rig->pose + 12 * i);
    }
    for (int e = 0; e < rig->k; e++) {
        int b = rig->effector[e];
        const double *T = rig->pose + 12 * b, *rest = rig->rest + 16 * b;
        double l = rig->length[b];
        /* y = rest_T (l, 0, 0, 1); x = T y */
        double y[3] = {rest[0] * l + rest[3], rest[4] * l + rest[7], rest[8] * l + rest[11]};
        for (int c = 0; c < 3; c++)
            rig->tips[3 * e + c] = T[4 * c] * y[0] + T[4 * c + 1] * y[1] + T[4 * c + 2] * y[2] + T[4 * c + 3];
    }
    rig->evaluations++;
    rig->watch->work += 200L * rig->m + 20L * rig->k;
}

/* Energy E = ||x(A) - q||^2 and the residual r (rows). */
static double energy_at(Rig *rig, const double *A, double *r) {
    forward_kinematics(rig, A);
    double E = 0.0;
    for (int i = 0; i < rig->rows; i++) {
        r[i] = rig->tips[i] - rig->targets[i];
        E += r[i] * r[i];
    }
    return E;
}

/* J (rows x n, row-major) at the pose of the last forward_kinematics.
 * Column of angle t_jc of an ancestor j of effector b: DEGREE * (axis x (x_b - o_j)),
 * o_j the origin of T_parent rest_T_j and the axis that angle's rotation axis in
 * the world (autograder/reference/analytic_jacobian.py derives the same from dR/dt). */
static void jacobian(Rig *rig, const double *A, double *J) {
    for (int t = 0; t < rig->rows; t++) {      /* row by row: the first call touches new memory */
        if (stopped(rig->watch, 4L * rig->n)) return;
        memset(J + (size_t)t * rig->n, 0, sizeof(double) * rig->n);
    }
    for (int e = 0; e < rig->k; e++) {
        if (stopped(rig->watch, 30L * rig->m)) return;      /* J is then not used */
        const double *x = rig->tips + 3 * e;
        for (int j = rig->effector[e]; j >= 0; j = rig->parent[j]) {
            const double *P = rig->pivot_frame + 12 * j;
            double c2 = cos(A[3 * j + 1] * DEGREE), s2 = sin(A[3 * j + 1] * DEGREE);
            double c3 = cos(A[3 * j + 2] * DEGREE), s3 = sin(A[3 * j + 2] * DEGREE);
            /* local axes: t1 about Rx(t3) Rz(t2) e_x, t2 about Rx(t3) e_z, t3 about e_x */
            double local[3][3] = {{c2, c3 * s2, s3 * s2}, {0.0, -s3, c3}, {1.0, 0.0, 0.0}};
            double d[3] = {x[0] - P[3], x[1] - P[7], x[2] - P[11]};
            for (int c = 0; c < 3; c++) {
                double w[3];
                for (int i = 0; i < 3; i++)
                    w[i] = P[4 * i] * local[c][0] + P[4 * i + 1] * local[c][1] + P[4 * i + 2] * local[c][2];
                double *column = J + 3 * e * rig->n + 3 * j + c;
                column[0] = DEGREE * (w[1] * d[2] - w[2] * d[1]);
                column[rig->n] = DEGREE * (w[2] * d[0] - w[0] * d[2]);
                column[2 * rig->n] = DEGREE * (w[0] * d[1] - w[1] * d[0]);
            }
        }
    }
}

/* ---- least squares by the SVD ---- */

typedef struct {
    double *a, *tau, *norms, *w, *v, *y, *sigma;
    double *small_c, *small_tau, *coefficient;   /* 2q, q, q: damped_by_qr's and the SVD step's */
    int *pivot;
    Watch *watch;
} Workspace;

/* Householder QR with column pivoting of a (p x q, column-major, p >= q) in place:
 * A P = Q R. R above the diagonal, the reflectors' vectors below it (implicit leading 1),
 * tau their scales, pivot[j] the column of A in column j of A P (unfinished if the watch
 * stops the solve). Pivoting puts R's rows
 * in order of decreasing size, which makes the Jacobi sweeps on R^T converge in a few. */
static void householder_qr(double *a, int p, int q, double *tau, double *norms, int *pivot, int pivoting,
                           Watch *watch) {
    for (int j = 0; j < q; j++) {
        pivot[j] = j;
        double s = 0.0;
        for (int i = 0; i < p; i++) s += a[(size_t)j * p + i] * a[(size_t)j * p + i];
        norms[j] = s;
    }
    for (int j = 0; j < q; j++) {
        int best = j;
        if (pivoting)
            for (int c = j + 1; c < q; c++) if (norms[c] > norms[best]) best = c;
        if (best != j) {
            for (int i = 0; i < p; i++) {
                double t = a[(size_t)j * p + i];
                a[(size_t)j * p + i] = a[(size_t)best * p + i];
                a[(size_t)best * p + i] = t;
            }
            double t = norms[j]; norms[j] = norms[best]; norms[best] = t;
            int k = pivot[j]; pivot[j] = pivot[best]; pivot[best] = k;
        }
        double *col = a + (size_t)j * p;
        double norm = 0.0;
        for (int i = j; i < p; i++) norm += col[i] * col[i];
        norm = sqrt(norm);
        if (norm == 0.0) { tau[j] = 0.0; continue; }
        double alpha = col[j] > 0 ? -norm : norm;
        double v0 = col[j] - alpha;
        /* v = (1, col[j+1..]/v0), tau = -v0 / alpha (LAPACK's dlarfg) */
        for (int i = j + 1; i < p; i++) col[i] /= v0;
        tau[j] = -v0 / alpha;
        col[j] = alpha;
        for (int c = j + 1; c < q; c++) {
            if (stopped(watch, 3L * (p - j))) return;          /* the result is then not used */
            double *other = a + (size_t)c * p;
            double s = other[j];
            for (int i = j + 1; i < p; i++) s += col[i] * other[i];
            s *= tau[j];
            other[j] -= s;
            for (int i = j + 1; i < p; i++) other[i] -= s * col[i];
            if (pivoting) {      /* the norm left below row j (recomputed: downdating loses digits) */
                double rest = 0.0;
                for (int i = j + 1; i < p; i++) rest += other[i] * other[i];
                norms[c] = rest;
            }
        }
    }
}

/* x (p) <- Q^T x (transpose = 1) or Q x (transpose = 0) with the reflectors of householder_qr. */
static void apply_q(const double *a, int p, int q, const double *tau, double *x, int transpose) {
    for (int t = 0; t < q; t++) {
        int j = transpose ? t : q - 1 - t;
        if (tau[j] == 0.0) continue;
        const double *col = a + (size_t)j * p;
        double s = x[j];
        for (int i = j + 1; i < p; i++) s += col[i] * x[i];
        s *= tau[j];
        x[j] -= s;
        for (int i = j + 1; i < p; i++) x[i] -= s * col[i];
    }
}

/* One-sided Jacobi on M = R^T (R the q x q upper triangle of a, leading dimension p):
 * M V = W S with W's columns orthonormal (0 where sigma is 0), so R = V S W^T
 * (unfinished if the watch stops the solve). */
static void jacobi_svd(const double *a, int p, int q, double *w, double *v, double *sigma, double *norms,
                       Watch *watch) {
    for (int j = 0; j < q; j++)                     /* column j of R^T = row j of R */
        for (int i = 0; i < q; i++) w[j * q + i] = i >= j ? a[(size_t)i * p + j] : 0.0;
    for (int j = 0; j < q; j++)
        for (int i = 0; i < q; i++) v[j * q + i] = i == j ? 1.0 : 0.0;
    double tolerance = DBL_EPSILON * sqrt((double)q);    /* as LAPACK's dgesvj */
    double frobenius = 0.0;
    for (int t = 0; t < q * q; t++) frobenius += w[t] * w[t];
    /* columns below eps |R| are rounding noise: rotating them changes nothing above rounding */
    double negligible = DBL_EPSILON * DBL_EPSILON * frobenius;
    for (int sweep = 0; sweep < 60; sweep++) {
        int rotated = 0;
        for (int j = 0; j < q; j++) {
            double s = 0.0;
            for (int r = 0; r < q; r++) s += w[j * q + r] * w[j * q + r];
            norms[j] = s;
        }
        for (int i = 0; i < q - 1 && !stopped(watch, 6L * (q - i) * q); i++) {
            for (int j = i + 1; j < q; j++) {
                double alpha = norms[i], beta = norms[j];
                if (alpha <= negligible || beta <= negligible) continue;
                double *wi = w + i * q, *wj = w + j * q;
                double gamma = 0.0;
                for (int r = 0; r < q; r++) gamma += wi[r] * wj[r];
                if (gamma == 0.0 || fabs(gamma) <= tolerance * sqrt(alpha * beta)) continue;
                rotated = 1;
                double zeta = (beta - alpha) / (2.0 * gamma);
                double t = (zeta >= 0 ? 1.0 : -1.0) / (fabs(zeta) + sqrt(1.0 + zeta * zeta));
                double c = 1.0 / sqrt(1.0 + t * t), sn = c * t;
                for (int r = 0; r < q; r++) {
                    double x = wi[r], y = wj[r];
                    wi[r] = c * x - sn * y;
                    wj[r] = sn * x + c * y;
                }
                double *vi = v + i * q, *vj = v + j * q;
                for (int r = 0; r < q; r++) {
                    double x = vi[r], y = vj[r];
                    vi[r] = c * x - sn * y;
                    vj[r] = sn * x + c * y;
                }
                norms[i] = alpha - t * gamma;        /* the rotated pair's squared norms */
                norms[j] = beta + t * gamma;
            }
        }
        if (!rotated || watch->status != SOLVED) break;
    }
    for (int j = 0; j < q; j++) {
        double s = 0.0;
        for (int r = 0; r < q; r++) s += w[j * q + r] * w[j * q + r];
        sigma[j] = sqrt(s);
        for (int r = 0; r < q; r++) w[j * q + r] = sigma[j] > 0 ? w[j * q + r] / sigma[j] : 0.0;
    }
}

/* The damped step without the SVD (Levenberg-Marquardt's usual way, cheaper by a factor ~8):
 * with A P = Q R as in least_squares_step, the problem reduces to the q x q one
 *     min ||T w + c||^2 + damping ||w||^2,
 * T = R, c = (Q^T r)[:q], dz = P w (tall), or T = R^T, c = P^T r, dz = Q (w, 0) (wide),
 * solved by the QR of [T; sqrt(damping) I] (2q x q) and back substitution. The stacked matrix
 * has full rank (its singular values are sqrt(s^2 + damping)), so lstsq's cutoff cannot apply
 * when sqrt(damping) > rcond |R|_F >= rcond * largest: then this is lstsq's answer to rounding.
 * Returns 0 (nothing done) otherwise, and the SVD handles it. */
static int damped_by_qr(Workspace *ws, const double *a, int p, int q, int wide, const double *r,
                        double damping, double *dz) {
    int nf = wide ? p : q, rows = wide ? q : p;
    double frobenius = 0.0;
    for (int j = 0; j < q; j++)
        for (int i = 0; i <= j; i++) frobenius += a[(size_t)j * p + i] * a[(size_t)j * p + i];
    double rcond = DBL_EPSILON * (rows + nf);
    if (!(sqrt(damping) > rcond * sqrt(frobenius))) return 0;
    int m2 = 2 * q;
    double *stacked = ws->w;                /* 2q x q, column-major (w and v are contiguous: 2q^2) */
    double *y = ws->y, *c = ws->small_c, *tau = ws->small_tau;
    for (int j = 0; j < q; j++) {
        for (int i = 0; i < q; i++) {
            double t = wide ? (j <= i ? a[(size_t)i * p + j] : 0.0) : (i <= j ? a[(size_t)j * p + i] : 0.0);
            stacked[(size_t)j * m2 + i] = t;
            stacked[(size_t)j * m2 + q + i] = i == j ? sqrt(damping) : 0.0;
        }
    }
    if (wide) {
        for (int t = 0; t < q; t++) c[t] = r[ws->pivot[t]];
    } else {
        for (int t = 0; t < p; t++) y[t] = r[t];
        apply_q(a, p, q, ws->tau, y, 1);
        for (int t = 0; t < q; t++) c[t] = y[t];
    }
    for (int t = q; t < m2; t++) c[t] = 0.0;
    householder_qr(stacked, m2, q, tau, ws->sigma, ws->pivot + q, 0, ws->watch);
    if (ws->watch->status != SOLVED) return 1;          /* stopped: dz is not used */
    apply_q(stacked, m2, q, tau, c, 1);
    for (int i = q - 1; i >= 0; i--) {       /* R2 w = -c[:q] */
        double s = -c[i];
        for (int j = i + 1; j < q; j++) s -= stacked[(size_t)j * m2 + i] * c[j];
        c[i] = s / stacked[(size_t)i * m2 + i];
    }
    if (wide) {
        for (int t = 0; t < p; t++) y[t] = t < q ? c[t] : 0.0;
        apply_q(a, p, q, ws->tau, y, 0);
        for (int t = 0; t < nf; t++) dz[t] = y[t];
    } else {
        for (int t = 0; t < nf; t++) dz[ws->pivot[t]] = c[t];
    }
    return 1;
}

/* dz (nf) minimising ||B dz + r||^2 + damping ||dz||^2, B = the columns `columns` (nf of them)
 * of J (rows x n, row-major); damping = 0: the least-norm least-squares (Gauss-Newton) step.
 * When the watch stops the solve, dz is left unfinished (the caller checks the watch).
 *
 * With A = B (tall) or A = B^T (wide), p x q, p >= q: A P = Q R and R = V S W^T (jacobi_svd),
 * so A = (Q V) S (P W)^T. Tall: dz = -P W f(S) V^T (Q^T r)[:q].
 * Wide: B = (P W) S (Q V)^T, so dz = -Q V f(S) W^T P^T r.
 * f(s) = 1/s for Gauss-Newton (0 at or below lstsq's cutoff), s / (s^2 + damping) damped. */
static void least_squares_step(Workspace *ws, const double *J, int rows, int n, const int *columns,
                               int nf, const double *r, double damping, double *dz) {
    if (nf == 0) return;
    int wide = nf > rows;
    int p = wide ? nf : rows, q = wide ? rows : nf;
    double *a = ws->a;
    for (int c = 0; c < q && !stopped(ws->watch, 10L * p); c++)     /* (strided reads: 10 units each) */
        for (int i = 0; i < p; i++)
            a[(size_t)c * p + i] = wide ? J[c * n + columns[i]] : J[i * n + columns[c]];
    if (ws->watch->status != SOLVED) return;
    householder_qr(a, p, q, ws->tau, ws->norms, ws->pivot, 1, ws->watch);
    if (ws->watch->status != SOLVED) return;            /* stopped: dz is not used */
    double *y = ws->y;                      /* p */
    if (damping > 0 && damped_by_qr(ws, a, p, q, wide, r, damping, dz)) return;
    jacobi_svd(a, p, q, ws->w, ws->v, ws->sigma, ws->norms, ws->watch);
    if (ws->watch->status != SOLVED) return;
    double largest = 0.0;
    for (int i = 0; i < q; i++) if (ws->sigma[i] > largest) largest = ws->sigma[i];
    int stacked_rows = damping > 0 ? rows + nf : rows;       /* lstsq's matrix: [B; sqrt(damping) I] */
    double rcond = DBL_EPSILON * (stacked_rows > nf ? stacked_rows : nf);
    double cutoff = damping > 0 ? rcond * sqrt(largest * largest + damping) : rcond * largest;
    double *coefficient = ws->coefficient;
    const double *left = wide ? ws->w : ws->v;    /* the factor applied to (permuted / rotated) r */
    const double *right = wide ? ws->v : ws->w;
    if (wide) {
        for (int t = 0; t < q; t++) y[t] = r[ws->pivot[t]];          /* P^T r */
    } else {
        for (int t = 0; t < p; t++) y[t] = r[t];
        apply_q(a, p, q, ws->tau, y, 1);                             /* Q^T r */
    }
    for (int i = 0; i < q; i++) {
        double c = 0.0;
        for (int t = 0; t < q; t++) c += left[i * q + t] * y[t];
        double s = ws->sigma[i], f;
        if (damping > 0) f = sqrt(s * s + damping) > cutoff ? s / (s * s + damping) : 0.0;
        else f = s > cutoff ? 1.0 / s : 0.0;
        coefficient[i] = -f * c;
    }
    for (int t = 0; t < p; t++) y[t] = 0.0;
    for (int i = 0; i < q; i++)
        for (int t = 0; t < q; t++) y[t] += right[i * q + t] * coefficient[i];
    if (wide) {
        apply_q(a, p, q, ws->tau, y, 0);                             /* Q (V f c) */
        for (int t = 0; t < nf; t++) dz[t] = y[t];
    } else {
        for (int t = 0; t < nf; t++) dz[ws->pivot[t]] = y[t];        /* P (W f c) */
    }
}

/* ---- the solvers, as in autograder/lab/solvers.py ---- */

static void project(const Rig *rig, const double *z, double *out) {
    for (int i = 0; i < rig->n; i++) {
        double x = z[i];
        if (x < rig->lower[i]) x = rig->lower[i];
        if (x > rig->upper[i]) x = rig->upper[i];
        out[i] = x;
    }
}

typedef struct {
    Rig *rig;
    Workspace ws;
    double *J, *r, *gradient, *dz, *trial, *trial_r, *fixed, *shifted, *free_dz;
    int *free, *columns;
    int max_halvings;
} Solver;

/* reference.line_search from max_step = 1: sigma, and in trial / *trial_energy the point taken. */
static double line_search(Solver *s, const double *z, double energy, double *trial_energy) {
    double sigma = 1.0;
    int n = s->rig->n;
    for (int h = 0; h <= s->max_halvings; h++) {
        for (int i = 0; i < n; i++) s->trial[i] = z[i] + sigma * s->dz[i];
        project(s->rig, s->trial, s->trial);
        double e = energy_at(s->rig, s->trial, s->trial_r);
        if (e < energy) { *trial_energy = e; return sigma; }
        sigma /= 2;
    }
    return 0.0;
}

static void free_angles(const Rig *rig, const double *z, const double *gradient, int *free) {
    for (int i = 0; i < rig->n; i++) {
        int held_low = z[i] <= rig->lower[i] && gradient[i] > 0;
        int held_high = z[i] >= rig->upper[i] && gradient[i] < 0;
        free[i] = !(held_low || held_high || rig->lower[i] == rig->upper[i]);
    }
}

static double projected_gradient_norm(const Rig *rig, const double *z, const double *gradient) {
    double largest = 0.0;
    for (int i = 0; i < rig->n; i++) {
        double x = z[i] - gradient[i];
        if (x < rig->lower[i]) x = rig->lower[i];
        if (x > rig->upper[i]) x = rig->upper[i];
        double d = fabs(x - z[i]);
        if (d > largest) largest = d;
    }
    return largest;
}

/* solvers._step: the step over the free angles of (J, r), 0 elsewhere, into s->dz. */
static void step(Solver *s, const double *r, const int *free, double damping, double *out) {
    int n = s->rig->n, nf = 0;
    for (int i = 0; i < n; i++) if (free[i]) s->columns[nf++] = i;
    least_squares_step(&s->ws, s->J, s->rig->rows, n, s->columns, nf, r, damping, s->free_dz);
    for (int i = 0; i < n; i++) out[i] = 0.0;
    for (int t = 0; t < nf; t++) out[s->columns[t]] = s->free_dz[t];
}

/* solvers.bounded_step into s->dz. */
static void bounded_step(Solver *s, const double *z, const double *r, double damping) {
    const Rig *rig = s->rig;
    int n = rig->n, rows = rig->rows;
    for (int i = 0; i < n; i++) s->fixed[i] = 0.0;
    for (;;) {
        /* r + J fixed */
        for (int t = 0; t < rows; t++) {
            double acc = 0.0;
            for (int i = 0; i < n; i++) acc += s->J[t * n + i] * s->fixed[i];
            s->shifted[t] = r[t] + acc;
        }
        step(s, s->shifted, s->free, damping, s->dz);
        if (stopped(rig->watch, (long)rows * n)) return;      /* dz is not used */
        for (int i = 0; i < n; i++) s->dz[i] += s->fixed[i];
        int first = -1;
        double nearest = INFINITY;
        for (int i = 0; i < n; i++) {
            double moved = z[i] + s->dz[i];
            int low = moved < rig->lower[i], high = moved > rig->upper[i];
            if (!((low || high) && s->free[i])) continue;
            double limit = low ? rig->lower[i] : rig->upper[i];
            double reach = (limit - z[i]) / s->dz[i];
            if (reach < nearest || first < 0) { nearest = reach; first = i; }
        }
        if (first < 0) return;
        double moved = z[first] + s->dz[first];
        double limit = moved < rig->lower[first] ? rig->lower[first] : rig->upper[first];
        s->fixed[first] = limit - z[first];
        s->free[first] = 0;
    }
}

typedef struct {
    double *energies, *seconds, *iterates;
    int capacity, recorded;
    struct timespec begin;
} Record;

static void record(Record *rec, const double *z, int n, double energy, double floor) {
    if (rec->recorded >= rec->capacity) return;
    rec->energies[rec->recorded] = energy < floor ? energy : floor;
    rec->seconds[rec->recorded] = seconds_since(&rec->begin);
    if (rec->iterates) memcpy(rec->iterates + (size_t)rec->recorded * n, z, n * sizeof(double));
    rec->recorded++;
}

/* When to give a start up for the next one (stall_window = 0: never, as the Python solvers):
 * after an iteration that leaves E >= enough and above stall_ratio times E stall_window
 * iterations before, i.e. it is settling on a KKT point with E > 0 (a limit-pinned local
 * minimum: on reachable targets the next start does better there). */
typedef struct {
    int window;
    double ratio, enough;
} Stall;

#define STALL_WINDOW_MAX 32

/* One start: solvers.gauss_newton or solvers._levenberg_marquardt_from. z (n) in: the start, out: the end.
 * Energies are recorded as min(E, floor) (the best of the earlier starts, as levenberg_marquardt does).
 * Returns E at z; a start whose E is not finite returns at once (ik_solve reports it). When the watch
 * stops the solve, z is the last iterate taken (a step under way is dropped). */
static double solve_from(Solver *s, int method, int iterations, double tolerance, double converged,
                         double *z, Record *rec, double floor, long *iterations_done, Stall stall) {
    Rig *rig = s->rig;
    int n = rig->n;
    project(rig, z, z);
    double energy = energy_at(rig, z, s->r);
    if (!isfinite(energy)) return energy;
    record(rec, z, n, energy, floor);
    double damping = -1.0;
    double history[STALL_WINDOW_MAX + 1];        /* E of this start, ring buffer by iteration */
    history[0] = energy;
    for (int it = 0; it < iterations; it++) {
        if (stall.window > 0 && it >= stall.window && energy >= stall.enough &&
            energy > stall.ratio * history[(it - stall.window) % (STALL_WINDOW_MAX + 1)])
            break;
        jacobian(rig, z, s->J);
        if (stopped(rig->watch, 2L * rig->rows * n)) break;
        /* gradient = 2 J^T r, in blocks of 64 angles with a poll before each (strided reads) */
        for (int block = 0; block < n && !stopped(rig->watch, 640L * rig->rows); block += 64) {
            for (int i = block; i < n && i < block + 64; i++) {
                double acc = 0.0;
                for (int t = 0; t < rig->rows; t++) acc += s->J[t * n + i] * s->r[t];
                s->gradient[i] = 2 * acc;
            }
        }
        if (rig->watch->status != SOLVED) break;
        if (energy < converged || projected_gradient_norm(rig, z, s->gradient) < tolerance) break;
        free_angles(rig, z, s->gradient, s->free);
        (*iterations_done)++;
        double trial_energy = energy;
        if (method == GAUSS_NEWTON) {
            step(s, s->r, s->free, 0.0, s->dz);
            if (rig->watch->status != SOLVED) break;
            double sigma = line_search(s, z, energy, &trial_energy);
            if (sigma == 0) break;
        } else {
            if (damping < 0) {
                double largest = 0.0;
                for (int block = 0; block < n && !stopped(rig->watch, 640L * rig->rows); block += 64) {
                    for (int i = block; i < n && i < block + 64; i++) {
                        double column = 0.0;
                        for (int t = 0; t < rig->rows; t++) column += s->J[t * n + i] * s->J[t * n + i];
                        if (column > largest) largest = column;
                    }
                }
                if (rig->watch->status != SOLVED) break;
                damping = 1e-3 * (largest > 1e-12 ? largest : 1e-12);
            }
            bounded_step(s, z, s->r, damping);
            if (rig->watch->status != SOLVED) break;
            double sigma = line_search(s, z, energy, &trial_energy);
            if (sigma == 1.0) damping /= 3;
            else if (sigma > 0) damping *= 2;
            else {
                damping *= 10;
                if (damping > 1e16) break;
            }
            if (sigma == 0) {
                record(rec, z, n, energy, floor);      /* z unchanged: project(z + 0 dz) = z */
                history[(it + 1) % (STALL_WINDOW_MAX + 1)] = energy;
                continue;
            }
        }
        memcpy(z, s->trial, n * sizeof(double));
        memcpy(s->r, s->trial_r, rig->rows * sizeof(double));
        energy = trial_energy;
        record(rec, z, n, energy, floor);
        history[(it + 1) % (STALL_WINDOW_MAX + 1)] = energy;
    }
    return energy;
}

/* Size of the double workspace ik_solve needs for m bones and k effectors (it allocates it;
 * above MAX_WORKSPACE_DOUBLES it refuses), -1 if m or k is not positive. */
long ik_workspace_doubles(int m, int k) {
    if (m < 1 || k < 1) return -1;
    long n = 3L * m, rows = 3L * k, p = n > rows ? n : rows, q = n < rows ? n : rows;
    return 36L * m + 4 * rows + rows * n + 7 * n + p * q + 7 * q + 2 * q * q + p + 16;
}

/* The checks of the skeleton's arrays (see the top of this file). position (m) is scratch.
 * Returns SOLVED or the status, with *fault the index at fault. */
static int check_rig(int m, const int *order, const int *parent, const double *rest, const double *length,
                     const double *lower, const double *upper, int k, const int *effector, int *position,
                     long *fault) {
    for (int i = 0; i < m; i++) position[i] = -1;
    for (int o = 0; o < m; o++) {
        int i = order[o];
        *fault = o;
        if (i < 0 || i >= m || position[i] >= 0) return BAD_ORDER;
        position[i] = o;
    }
    for (int o = 0; o < m; o++) {          /* every parent placed before its child: no cycle either */
        int i = order[o], p = parent[i];
        *fault = i;
        if (p != -1 && !(p >= 0 && p < m && position[p] < o)) return BAD_PARENT;
    }
    for (int e = 0; e < k; e++) {
        *fault = e;
        if (effector[e] < 0 || effector[e] >= m) return BAD_EFFECTOR;
    }
    for (int i = 0; i < m; i++) {          /* the 12 numbers of rest_T ik_solve reads, and the length */
        *fault = i;
        for (int t = 0; t < 12; t++) if (!isfinite(rest[16 * i + t])) return REST_OR_LENGTH_NOT_FINITE;
        if (!isfinite(length[i])) return REST_OR_LENGTH_NOT_FINITE;
    }
    for (int i = 0; i < 3 * m; i++) {      /* !(lower <= upper) is also true when either is NaN */
        *fault = i;
        if (!(lower[i] <= upper[i]) || lower[i] == INFINITY || upper[i] == -INFINITY) return BAD_LIMITS;
    }
    *fault = -1;
    return SOLVED;
}

/* The whole solve. Returns a status (the enum at the top): SOLVED; STOPPED_AT_TIME_LIMIT or
 * INTERRUPTED with the best so far in z_out and info; a negative status, nothing solved, when an
 * argument is wrong (info[INFO_FAULT] says which index) or memory is short.
 *
 * starts x n start points (the first is z0; each is projected); method GAUSS_NEWTON or
 * LEVENBERG_MARQUARDT; per start at most `iterations`, stopping at E < converged or a
 * KKT point (projected gradient norm < tolerance); after a start whose E < enough, no
 * more starts; a start that stalls above enough (Stall, stall_window in 1..32, 0: off) is
 * given up for the next. z_out: the best end. energies/seconds (capacity): E after each iteration
 * of every start run, one after another, as the best so far (solvers.levenberg_marquardt);
 * iterates (capacity x n) the angles there, or NULL. info[INFO_SIZE]: recorded, starts
 * run, the best start, iterations, FK evaluations, the fault. time_limit: seconds (> 0;
 * INFINITY: none), checked about every millisecond of work. hooks: Python's (see
 * PythonHooks) or NULL. */
int ik_solve(int m, const int *order, const int *parent, const double *rest, const double *length,
             const double *lower, const double *upper, int k, const int *effector,
             const double *targets, int method, int iterations, double tolerance,
             double converged, double enough, int stall_window, double stall_ratio,
             int max_halvings, int starts,
             const double *start_points, double *z_out, int capacity, double *energies,
             double *seconds, double *iterates, long *info, double time_limit, const PythonHooks *hooks) {
    Record rec = {energies, seconds, iterates, capacity, 0, {0, 0}};
    if (!info) return BAD_ARGUMENT;
    for (int i = 0; i < INFO_SIZE; i++) info[i] = 0;
    info[INFO_FAULT] = -1;
    if (stall_window < 0 || stall_window > STALL_WINDOW_MAX) return BAD_STALL_WINDOW;
    long workspace = ik_workspace_doubles(m, k);
    if (workspace < 0 || workspace > MAX_WORKSPACE_DOUBLES
        || (method != GAUSS_NEWTON && method != LEVENBERG_MARQUARDT) || iterations < 0 || starts < 1
        || max_halvings < 0 || max_halvings > MAX_HALVINGS_LIMIT || capacity < 0 || !(time_limit > 0)
        || (hooks && !(hooks->release_gil && hooks->take_gil && hooks->check_signals))
        || !order || !parent || !rest || !length || !lower || !upper || !effector || !targets
        || !start_points || !z_out || (capacity > 0 && !(energies && seconds)))
        return BAD_ARGUMENT;
    for (int i = 0; i < 3 * k; i++) if (!isfinite(targets[i])) { info[INFO_FAULT] = i; return TARGET_NOT_FINITE; }
    for (long i = 0; i < 3L * m * starts; i++)
        if (!isfinite(start_points[i])) { info[INFO_FAULT] = i / (3L * m); return START_NOT_FINITE; }
    clock_gettime(CLOCK_MONOTONIC, &rec.begin);
    int n = 3 * m, rows = 3 * k;
    int p = n > rows ? n : rows, q = n < rows ? n : rows;
    double *memory = malloc(sizeof(double) * (size_t)workspace);
    int *integers = malloc(sizeof(int) * (size_t)(2 * n + 2 * q + m + 1));
    if (!memory || !integers) { free(memory); free(integers); return NO_MEMORY; }
    int status = check_rig(m, order, parent, rest, length, lower, upper, k, effector,
                           integers, &info[INFO_FAULT]);
    if (status != SOLVED) { free(memory); free(integers); return status; }
    Watch watch = {0, SOLVED, time_limit, rec.begin, {NULL, NULL, NULL}, NULL};
    if (hooks) {
        watch.hooks = *hooks;
        watch.thread_state = watch.hooks.release_gil();      /* other Python threads run meanwhile */
    }
    double *cursor = memory;
#define TAKE(count) (cursor += (count), cursor - (count))
    Rig rig = {m, k, n, rows, order, parent, effector, rest, length, lower, upper, targets,
               TAKE(12 * m), TAKE(12 * m), TAKE(12 * m), TAKE(rows), 0, &watch};
    for (int i = 0; i < m; i++) {
        double r12[12];
        affine_from_4x4(rest + 16 * i, r12);
        rigid_inverse(r12, rig.rest_inverse + 12 * i);
    }
    Solver s;
    s.rig = &rig;
    s.max_halvings = max_halvings;
    s.J = TAKE(rows * n);
    s.r = TAKE(rows);
    s.trial_r = TAKE(rows);
    s.shifted = TAKE(rows);
    s.gradient = TAKE(n);
    s.dz = TAKE(n);
    s.trial = TAKE(n);
    s.fixed = TAKE(n);
    s.free_dz = TAKE(n);
    double *z = TAKE(n), *best = TAKE(n);
    s.ws.a = TAKE(p * q);
    s.ws.tau = TAKE(q);
    s.ws.w = TAKE(q * q);
    s.ws.v = TAKE(q * q);
    s.ws.sigma = TAKE(q);
    s.ws.norms = TAKE(q);
    s.ws.y = TAKE(p);
    s.ws.small_c = TAKE(2 * q);
    s.ws.small_tau = TAKE(q);
    s.ws.coefficient = TAKE(q);
#undef TAKE
    s.ws.watch = &watch;
    s.free = integers;
    s.columns = integers + n;
    s.ws.pivot = integers + 2 * n;
    long iterations_done = 0;
    double best_energy = INFINITY;
    int best_start = 0, run = 0;
    for (; run < starts; run++) {
        memcpy(z, start_points + (size_t)run * n, n * sizeof(double));
        /* the last start is never given up */
        Stall stall = {run + 1 < starts ? stall_window : 0, stall_ratio, enough};
        double energy = solve_from(&s, method, iterations, tolerance, converged, z, &rec,
                                   run == 0 ? INFINITY : best_energy, &iterations_done, stall);
        if (!isfinite(energy)) { status = ENERGY_NOT_FINITE; info[INFO_FAULT] = run; break; }
        if (run == 0 || energy < best_energy) {
            best_energy = energy;
            best_start = run;
            memcpy(best, z, n * sizeof(double));
        }
        if (best_energy < enough || watch.status != SOLVED) { run++; break; }
    }
    if (status == SOLVED) {
        status = watch.status;
        memcpy(z_out, best, n * sizeof(double));
        info[INFO_RECORDED] = rec.recorded;
        info[INFO_STARTS_RUN] = run;
        info[INFO_BEST_START] = best_start;
        info[INFO_ITERATIONS] = iterations_done;
        info[INFO_EVALUATIONS] = rig.evaluations;
    }
    if (hooks) watch.hooks.take_gil(watch.thread_state);
    free(memory);
    free(integers);
    return status;
}

/* ik_solve's arguments in one struct, so that a caller (ctypes) passes one pointer: converting
 * two dozen arguments on every call cost more than solving the robot arm. Same meanings. */
typedef struct {
    int m;
    const int *order, *parent;
    const double *rest, *length, *lower, *upper;
    int k;
    const int *effector;
    const double *targets;
    int method, iterations;
    double tolerance, converged, enough;
    int stall_window;
    double stall_ratio;
    int max_halvings, starts;
    const double *start_points;
    double *z_out;
    int capacity;
    double *energies, *seconds, *iterates;
    long *info;
    double time_limit;
    const PythonHooks *hooks;
} IKCall;

int ik_solve_call(const IKCall *c) {
    if (!c) return BAD_ARGUMENT;
    return ik_solve(c->m, c->order, c->parent, c->rest, c->length, c->lower, c->upper, c->k, c->effector,
                    c->targets, c->method, c->iterations, c->tolerance, c->converged, c->enough,
                    c->stall_window, c->stall_ratio, c->max_halvings, c->starts, c->start_points,
                    c->z_out, c->capacity, c->energies, c->seconds, c->iterates, c->info,
                    c->time_limit, c->hooks);
}
