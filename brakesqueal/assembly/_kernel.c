/* Stepping kernel of the pin-on-disc model (thesis eq. 5.3): exact first-order-hold
 * stepping of the linear modal part, implicit solve of the nodal contact and friction
 * forces and of the mistuning masses' point forces at the end of each step.
 *
 * x' = A x + B (Bu u + f),  x = [q, q'],  B = [0; I]  (mass-normalised modes, M = I)
 * A holds disc + pin + the linear contact springs and dampers (k_n, c_n, k_t, c_t);
 * u are the nodal inputs [mu P~ (friction), P - P~ (normal force removed where a node
 * is out of contact), T - T~ (tangential force removed there)], f modal forces
 * (static load, mistuning masses, rotation residual). Over a step h, with inputs
 * linear in time:  x1 = Phi x0 + Gs g0 + Ge g1  (Gs = Gamma0 - Gamma1/h, Ge = Gamma1/h).
 * The end inputs solve  u1 = g(C x1)  (Newton, analytic tangent) together with the mass
 * equations  um_j = -m_j d2/dt2 w(r_j, theta_j(t))  (eqs. C.5-C.7 written as a point
 * force). Step size h0 / 2^k chosen by the difference between the corrector and a
 * linear extrapolation of the inputs (an estimate of the FOH error).
 *
 * Built by brakesqueal.assembly.kernel with the system C compiler; no Python calls.
 */
#include <math.h>
#include <string.h>
#include <stdint.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

/* sizes: the defaults below, or -D flags of a larger build (brakesqueal.assembly.kernel.KernelSizes;
   bs_sizes reports them, load_kernel checks them against the Python mirror) */
#ifndef MAXM
#define MAXM 96   /* nodal unknowns (3 x nodes) + masses */
#endif
#ifndef MAXNC
#define MAXNC 32  /* contact nodes */
#endif
#ifndef MAXMASS
#define MAXMASS 32
#endif
#ifndef MAXN
#define MAXN 256  /* modes */
#endif
#ifndef MAXND
#define MAXND 128 /* disc modes */
#endif
#define MAXR 8     /* rank of the low-rank contact solve */
#define MAXLEV 12  /* step levels (StepperOptions.levels <= 12) */

typedef struct {
    /* sizes */
    int n, nd, nc, nb, nmass, levels, law, unilateral;
    /* per level, column-major ("_t": stored transposed): Phi (N2 x N2), Gsu/Geu (N2 x mc),
       Gsf/Gef (N2 x n; the masses' columns, _kernel_mass.c); row-major: Ye (ny x mc) = Cy Geu, Yef (ny x nd) = Cy Gef[:, :nd];
       gl: (N2 x 2) start and end response to the load, Gs phi_load and Ge phi_load */
    const double *Phi, *Gsu, *Geu, *Gsf, *Gef, *Ye, *Yef, *gl;
    /* the same for the inputs held at their end value over the step (Gamma0 = Gs + Ge; the
       L-stable fallback of the smallest step): Gzu (N2 x mc, column-major), Yz = Cy Gzu;
       YeT, YzT: Ye and Yz column-major (the products with the end inputs skip the inputs that
       are zero: the normal and tangential corrections of the nodes in contact) */
    const double *Gzu, *Yz, *YeT, *YzT;
    const double *WnT, *VtT;  /* n x nc (column-major Wn, Vt): y = [Wn q, Wn q', Vt q, Vt q'] */
    const double *A2;     /* n x N2  : acceleration rows of A */
    const double *Bu;     /* n x mc  : modal force per unit nodal input */
    const double *kn, *cn, *kt, *ct, *radii;  /* nc */
    const double *law_p;  /* friction law parameters */
    const double *phi_load; /* n */
    const double *mass, *mass_W, *mass_angle0; /* nmass, nmass x nd, nmass */
    const int *mode_n, *mode_kind; /* nd */
    const double *G;      /* nd x nd pair matrix (eq. 2.5) */
    const double *dvec;   /* nd : 2 zeta omega */
    double omega_ref;     /* speed the propagators were built at [rad/s] */
    double h_min;         /* smallest step [s]; level k has h = h_min 2^(levels-1-k) */
    double min_ref_speed, friction_scale, damping_onset;
    double rtol, atol, newton_tol;
    int max_newton;
    double chord_factor; /* keep the Jacobian while the residual falls by this factor per iteration */
    int accept_level;    /* the error estimate refines the step down to this level; only Newton
                            failures refine below it (to levels - 1) */
    /* low-rank contact solve (0 < nr <= MAXR; 0: off): the friction inputs reach the modes only
       through Bu_f = -Vt^T = -Q S Ur^T of rank nr (2 for the pin tip: its tangential translation
       and rocking), so while every node is in full contact the end-of-step equations reduce to
       w = Ur^T g(yf + Lr w) in w = Ur^T z_f (with masses: and the mass rows, in [w, um]).
       Ur (nc x nr), per level Lr = Ye_f Ur (ny x nr) */
    int nr;
    const double *Ur, *Lr;
    const double *Gsr, *Ger; /* per level (N2 x nr, column-major): Gs Bu_f Ur, Ge Bu_f Ur, the
                                friction inputs' response through their nr combinations */
    /* modal form (modal = 1; at the speed of the propagators; mistuning masses: _kernel_mass.c):
       the state xi = T^-1 x in the real eigenbasis of A, where Phi is block diagonal (2 x 2 per
       pair of eigenvalues: Lam, 4 numbers a block, per level); Gsum, Geum, Gsrm, Germ, glm: the
       input matrices above in that basis; Cm: the factored output rows below times T
       (column-major; rows in the order of outputs_m); T, Ti (column-major) convert */
    int modal;
    const double *Lam, *Gsum, *Geum, *Gsrm, *Germ, *glm, *Cm, *T, *Ti;
    int lin_start;  /* start the reduced Newton from the last solution's linearisation (bs_state.lin_*) */
    /* factored outputs of the modal form: Wn = Un Rn, Vt = Uv Rv (orthonormal Un, nc x rn, and
       Uv, nc x rv, row-major; the singular values dropped are below rounding), so Cm holds the
       2 rn + rv (+ rv) rows [Rn q, Rn q', Rv q', (Rv q)] and the nodal outputs are expanded */
    int rn, rv;
    const double *Un, *Uv;
    /* mistuning masses (_kernel_mass.c): the largest rotation from the reference angle of the
       Taylor expansions of their columns [rad] (0: evaluated directly every step); the owner's
       work array of the expansion coefficients (bs_mass_cache_len doubles, zero: none yet);
       modal form with masses: Gefm, Gsfm per level (nd x N2: Ti Ge, Ti Gs columns of the disc
       modes), A2m = (A2 T) rows of the disc modes, Tq, Tv: the rows of T of their q and q'
       (nd x N2 each, row-major) */
    double mass_dtheta;
    double *mcache;
    const double *Gefm, *Gsfm, *A2m, *Tq, *Tv;
    /* per level (N2 x nd, column-major): Gamma0 = Gs + Ge on the disc modes, the response to the
       rotation residual held over the step */
    const double *Gzf;
    /* per node (nc) or NULL (none): the compression at which the normal spring is unloaded, the
       law's P~ = k_n (delta - gap) + c_n w delta' (the tangent law about a static state where
       P0 != k_n delta0: a pressure-dependent stiffness, disc_brake.DiscBrake) */
    const double *gap;
} bs_model;

/* The factorised Newton matrix. Rows that are identities (an input that is identically zero
 * over the iteration: the normal correction of a node in full contact, the tangential one of a
 * node in contact) are solved directly; only the others are factorised (13 of 26 unknowns
 * while every node is in contact). Kept in the state from step to step: the next step at the
 * same level starts its chord iterations with it (refreshed when they stall), so that smooth
 * stretches factorise rarely; `level` < 0 or `valid` = 0: not reusable. */
typedef struct {
    int mt, na, nt, level, valid;
    int act[MAXM], triv[MAXM], piv[MAXM];
    int unit[MAXM];          /* row i of J is the unit row e_i (set where J is assembled) */
    double J[MAXM * MAXM];   /* full Jacobian (row-major, mt x mt) */
    double Jr[MAXM * MAXM];  /* LU of the active block (na x na) */
} newton_mat;

typedef struct {
    double t;
    double x[2 * MAXN];
    double u[MAXM];       /* nodal inputs at t (mc) then mass forces (nmass) */
    double u_prev[MAXM];  /* inputs one step back, for the predictor */
    double h_prev;
    double fs_rot[MAXND]; /* rotation residual force at t (disc modes) */
    int level, calm;
    int64_t steps, rejected, newton_iters, newton_fail, euler_steps;
    int has_prev;
    /* work space of the mass columns (kept here so that instances share no memory) */
    double E[MAXMASS][2 * MAXN], Ym[MAXMASS][4 * MAXNC], a[MAXMASS][2 * MAXN];  /* a: aA of _kernel_mass.c */
    newton_mat jac;       /* the last factorised Newton matrix */
    double xi[2 * MAXN];  /* the state in the modal basis (bs_model.modal) */
    int xi_ok, x_stale;   /* xi holds the state / x is behind xi (x is current after every
                             bs_advance; whoever changes x or the basis sets xi_ok = 0) */
    /* the last reduced solve's law evaluation (newton_lr, _kernel_contact.c): its contact outputs
       y* = [delta, delta', s'] (3 x nc), friction inputs g*, their tangent q* = [dg/ddelta,
       dg/ddelta', dg/ds'] (3 x nc) and unknowns v* = [w, um]; lin_ok = 0: none (the next start
       extrapolates) */
    double lin_y[4 * MAXNC], lin_g[MAXNC], lin_dg[12 * MAXNC], lin_v[MAXR + MAXMASS];
    int lin_ok;
    double mref[MAXLEV * MAXMASS]; /* reference angles of the masses' expansions, per level and
                                      mass (_kernel_mass.c) */
    int mref_ok[MAXLEV * MAXMASS];
} bs_state;

/* friction laws: mu(V) and dmu/dV; ids as in brakesqueal.assembly.kernel.LAW_IDS */
static void friction(int law, const double *p, double v, double *mu, double *dmu)
{
    switch (law) {
    case 0: /* constant */
        *mu = p[0]; *dmu = 0.0; return;
    case 1: { /* smoothed Coulomb: mu_d tanh(V / eps) */
        double t = tanh(v / p[1]);
        *mu = p[0] * t; *dmu = p[0] / p[1] * (1.0 - t * t); return;
    }
    case 2: { /* Stribeck (1.5): p = mu_s, mu_d, v_s, delta, mu_v, eps */
        double a = fabs(v) / p[2], e = exp(-pow(a, p[3]));
        double g = p[1] + (p[0] - p[1]) * e, s = tanh(v / p[5]);
        double dg = a > 0 ? -(p[0] - p[1]) * e * p[3] * pow(a, p[3] - 1.0) * (v > 0 ? 1.0 : -1.0) / p[2] : 0.0;
        *mu = g * s + p[4] * v;
        *dmu = dg * s + g * (1.0 - s * s) / p[5] + p[4]; return;
    }
    case 3: { /* Pilipchuk-Ibrahim (1.6): p = mu_s, mu_d, alpha, beta */
        double d = p[0] - p[1], ax = fabs(p[2] * v), e = exp(-ax);
        double sech = 2.0 * e / (1.0 + e * e), g = p[1] + d * sech;
        double dg = -d * p[2] * tanh(p[2] * v) * sech, t = tanh(p[3] * v);
        *mu = g * t; *dmu = dg * t + g * p[3] * (1.0 - t * t); return;
    }
    default: { /* thesis (5.5): p = a1, alpha, beta, eta, mu_d */
        double v2 = v * v, den = v2 * v2 + p[1] * v2 + p[2], ev = p[3] * v;
        *mu = p[0] * v / den + 2.0 * p[4] / M_PI * atan(ev);
        *dmu = p[0] * (den - v * (4.0 * v2 * v + 2.0 * p[1] * v)) / (den * den)
               + 2.0 * p[4] / M_PI * p[3] / (1.0 + ev * ev);
        return;
    }
    }
}

void bs_friction(int law, const double *p, int k, const double *v, double *mu, double *dmu)
{
    for (int i = 0; i < k; i++) friction(law, p, v[i], mu + i, dmu + i);
}

/* y (+)= A x for A stored column-major (At: cols x rows): axpy form over the columns with
 * nonzero x_j, four at a time (y loaded and stored once per four columns; each y_i still sums
 * its terms one by one in column order, so the result is that of the plain column loop) */
static void gemv_t(const double *At, const double *x, double *y, int rows, int cols, int add)
{
    if (!add) memset(y, 0, (size_t)rows * sizeof(double));
    int nz[2 * MAXN + MAXM], k = 0;
    for (int j = 0; j < cols; j++) if (x[j] != 0.0) nz[k++] = j;
    int b = 0;
    for (; b + 4 <= k; b += 4) {
        const double *a0 = At + (size_t)nz[b] * rows, *a1 = At + (size_t)nz[b + 1] * rows;
        const double *a2 = At + (size_t)nz[b + 2] * rows, *a3 = At + (size_t)nz[b + 3] * rows;
        double x0 = x[nz[b]], x1 = x[nz[b + 1]], x2 = x[nz[b + 2]], x3 = x[nz[b + 3]];
        for (int i = 0; i < rows; i++) y[i] = (((y[i] + a0[i] * x0) + a1[i] * x1) + a2[i] * x2) + a3[i] * x3;
    }
    for (; b < k; b++) {
        const double *a = At + (size_t)nz[b] * rows;
        double xj = x[nz[b]];
        for (int i = 0; i < rows; i++) y[i] += a[i] * xj;
    }
}

/* y += A x for A column-major with leading dimension ld (rows of a taller matrix) */
static void gemv_ld(const double *At, int ld, const double *x, double *y, int rows, int cols)
{
    for (int j = 0; j < cols; j++) {
        double xj = x[j];
        if (xj == 0.0) continue;
        const double *a = At + (size_t)j * ld;
        for (int i = 0; i < rows; i++) y[i] += a[i] * xj;
    }
}

/* y = [Wn q, Wn q', Vt q, Vt q'] (Vt q only with tangential springs, nb > 2; else zero) */
static void outputs(const bs_model *m, const double *x, double *y)
{
    int n = m->n, nc = m->nc;
    gemv_t(m->WnT, x, y, nc, n, 0);
    gemv_t(m->WnT, x + n, y + nc, nc, n, 0);
    if (m->nb > 2) gemv_t(m->VtT, x, y + 2 * nc, nc, n, 0);
    else memset(y + 2 * nc, 0, nc * sizeof(double));
    gemv_t(m->VtT, x + n, y + 3 * nc, nc, n, 0);
}

/* a . b with four partial sums (a fixed order the compiler can vectorise without -ffast-math) */
static double dot(const double *a, const double *b, int n)
{
    double s0 = 0.0, s1 = 0.0, s2 = 0.0, s3 = 0.0;
    int i = 0;
    for (; i + 4 <= n; i += 4) {
        s0 += a[i] * b[i]; s1 += a[i + 1] * b[i + 1];
        s2 += a[i + 2] * b[i + 2]; s3 += a[i + 3] * b[i + 3];
    }
    for (; i < n; i++) s0 += a[i] * b[i];
    return (s0 + s1) + (s2 + s3);
}

static void matvec(const double *A, const double *x, double *y, int rows, int cols, int add)
{
    for (int i = 0; i < rows; i++) {
        double s = dot(A + (size_t)i * cols, x, cols);
        y[i] = add ? y[i] + s : s;
    }
}

/* LU with partial pivoting in place; returns 0 if singular */
static int lu_factor(double *J, int *piv, int m)
{
    for (int k = 0; k < m; k++) {
        int p = k; double big = fabs(J[k * m + k]);
        for (int i = k + 1; i < m; i++) if (fabs(J[i * m + k]) > big) { big = fabs(J[i * m + k]); p = i; }
        if (big == 0.0 || !isfinite(big)) return 0;
        piv[k] = p;
        if (p != k)
            for (int j = 0; j < m; j++) { double t = J[k * m + j]; J[k * m + j] = J[p * m + j]; J[p * m + j] = t; }
        double d = J[k * m + k];
        for (int i = k + 1; i < m; i++) {
            double f = J[i * m + k] / d;
            J[i * m + k] = f;
            if (f == 0.0) continue;
            for (int j = k + 1; j < m; j++) J[i * m + j] -= f * J[k * m + j];
        }
    }
    return 1;
}

static void lu_solve(const double *J, const int *piv, double *b, int m)
{
    for (int k = 0; k < m; k++) {
        if (piv[k] != k) { double t = b[k]; b[k] = b[piv[k]]; b[piv[k]] = t; }
        for (int i = k + 1; i < m; i++) b[i] -= J[i * m + k] * b[k];
    }
    for (int i = m - 1; i >= 0; i--) {
        double s = b[i];
        for (int j = i + 1; j < m; j++) s -= J[i * m + j] * b[j];
        b[i] = s / J[i * m + i];
    }
}

#include "_kernel_mass.c"

#include "_kernel_newton.c"  /* the nodal contact law and the Newton iteration of one step */

/* the low-rank full-contact Newton (newton_lr) */
#include "_kernel_contact.c"

#include "_kernel_step.c"  /* one step: free state, end inputs, error estimate, end state */

/* the nonzeros of the pair matrix G by row, in column order (at most 4 a row: a mode couples
 * with its partner of the same nodal diameter; dense = 1 where a row has more) */
typedef struct { int dense, cnt[MAXND], col[MAXND][4]; double val[MAXND][4]; } g_rows;

static void g_sparse(const bs_model *m, g_rows *gr)
{
    int nd = m->nd;
    gr->dense = 0;
    for (int i = 0; i < nd; i++) {
        gr->cnt[i] = 0;
        for (int l = 0; l < nd; l++) {
            double Gil = m->G[(size_t)i * nd + l];
            if (Gil == 0.0) continue;
            if (gr->cnt[i] == 4) { gr->dense = 1; return; }
            gr->col[i][gr->cnt[i]] = l;
            gr->val[i][gr->cnt[i]++] = Gil;
        }
    }
}

/* rotation residual at speed om, acceleration acc (propagators built at omega_ref):
 * f = -(C(om) - C(ref)) q' - (K(om, acc) - K(ref, 0)) q on the disc modes (eq. 2.5-2.8);
 * the sum over the nonzeros of G in column order (gr), or over all of G (gr->dense) */
static void rotation_residual(const bs_model *m, const g_rows *gr, const double *x, double om, double acc,
                              double *f)
{
    int nd = m->nd, n = m->n;
    double dw = om - m->omega_ref, d2 = om * om - m->omega_ref * m->omega_ref;
    for (int i = 0; i < nd; i++) {
        double sum = 0.0;
        int cnt = gr->dense ? nd : gr->cnt[i];
        for (int e = 0; e < cnt; e++) {
            int l = gr->dense ? e : gr->col[i][e];
            double Gil = gr->dense ? m->G[(size_t)i * nd + l] : gr->val[i][e];
            if (Gil == 0.0) continue;
            /* C: 2 om G;  K: acc G + om D G */
            sum += 2.0 * dw * Gil * x[n + l] + (acc * Gil + dw * m->dvec[i] * Gil) * x[l];
        }
        f[i] = -(sum - d2 * (double)(m->mode_n[i] * m->mode_n[i]) * x[i]);
    }
}

/* Advance by `ticks` smallest steps (h_min each) to the end of an interval over which the
 * speed goes linearly om0 -> om1 and the load N0 -> N1; ang0: rotation angle at the start.
 * Returns 0 on success, 1 if Newton failed at the smallest step, 2 on a non-finite state. */
static int advance(const bs_model *m, const g_rows *gr, bs_state *s, int64_t ticks, double om0, double om1,
                   double N0, double N1, double ang0)
{
    int n = m->n, N2 = 2 * n, mt = m->nb * m->nc + m->nmass;
    double span = ticks * m->h_min, acc = span > 0 ? (om1 - om0) / span : 0.0;
    double t0 = s->t, xnew[2 * MAXN], unew[MAXM];
    int64_t done = 0;
    while (done < ticks) {
        int lev = s->level;
        int64_t left = ticks - done;
        while ((1LL << (m->levels - 1 - lev)) > left) lev++;
        int64_t w = 1LL << (m->levels - 1 - lev);
        double tau0 = done * m->h_min, tau1 = (done + w) * m->h_min;
        double omA = om0 + acc * tau0, omB = om0 + acc * tau1;
        double ang1 = ang0 + om0 * tau1 + 0.5 * acc * tau1 * tau1;
        double NA = N0 + (N1 - N0) * (span > 0 ? tau0 / span : 0.0);
        double NB = N0 + (N1 - N0) * (span > 0 ? tau1 / span : 0.0);
        int modal = m->modal && m->omega_ref == omA && acc == 0.0;
        if (modal) sync_xi(m, s);
        else sync_x(m, s);
        if (m->omega_ref != omA || acc != 0.0) rotation_residual(m, gr, s->x, omA, acc, s->fs_rot);
        else memset(s->fs_rot, 0, m->nd * sizeof(double));
        (void)omB;
        double err = 0.0;
        int res = try_step(m, s, lev, omB, acc, ang1, NA, NB, xnew, unew, &err, 0, modal);
        if (res == STEP_NO_SOLUTION) { /* the trapezoidal equations have no solution even at the smallest step:
                          one step with the inputs held at their end value (sustained stick) */
            s->euler_steps++;
            sync_x(m, s);
            modal = 0;
            res = try_step(m, s, lev, omB, acc, ang1, NA, NB, xnew, unew, &err, 1, 0);
            if (res == STEP_NO_SOLUTION || res == STEP_ERROR_TOO_LARGE) return 1;
        }
        if (res == STEP_ERROR_TOO_LARGE || res == STEP_NEWTON_FAILED) {
            /* error: shrink by the levels the error asks for (h ~ err^(-1/3)), at least one,
               down to accept_level; Newton failure: one level, down to the smallest step */
            int down = 1, floor = res == STEP_NEWTON_FAILED ? m->levels - 1 : m->accept_level;
            if (res == STEP_ERROR_TOO_LARGE && err > 1.0) { double f = cbrt(err) / 0.9; while (down < 4 && (double)(1 << down) < f) down++; }
            s->rejected++;
            s->level = lev + down < floor ? lev + down : floor;
            s->calm = 0;
            continue;
        }
        for (int i = 0; i < N2; i++) if (!isfinite(xnew[i])) { sync_x(m, s); return 2; }
        memcpy(s->u_prev, s->u, mt * sizeof(double));
        memcpy(s->u, unew, mt * sizeof(double));
        if (modal) { memcpy(s->xi, xnew, N2 * sizeof(double)); s->x_stale = 1; }
        else { memcpy(s->x, xnew, N2 * sizeof(double)); s->xi_ok = 0; }
        s->h_prev = w * m->h_min;
        s->has_prev = 1;
        s->steps++;
        done += w;
        s->t = t0 + done * m->h_min;
        /* grow the step after calm steps: one level when the error allows twice the step
           (err < 0.1 ~ (0.9/2)^3), two when it allows four times (the level is kept when a step
           was only shortened to land on the end of the interval) */
        if (err < 0.1) s->calm++; else s->calm = 0;
        if (s->calm >= 2 && s->level > 0) {
            s->level -= (err < 0.01 && s->level > 1) ? 2 : 1;
            s->calm = 0;
        }
    }
    sync_x(m, s);
    return 0;
}

int bs_advance(const bs_model *m, bs_state *s, int64_t ticks, double om0, double om1,
               double N0, double N1, double ang0)
{
    g_rows gr;
    g_sparse(m, &gr);
    return advance(m, &gr, s, ticks, om0, om1, N0, N1, ang0);
}

/* Sampled run: n_samples intervals of `ticks` each; speed, load and angle at the n_samples + 1
 * sample times; writes the state after each interval into xout (n_samples x N2).
 * Returns the number of intervals done (< n_samples on failure; then *status is set). */
int64_t bs_run(const bs_model *m, bs_state *s, int64_t n_samples, int64_t ticks, const double *om,
               const double *load, const double *ang, double *xout, int *status)
{
    int N2 = 2 * m->n;
    g_rows gr;
    g_sparse(m, &gr);
    *status = 0;
    for (int64_t i = 0; i < n_samples; i++) {
        int rc = advance(m, &gr, s, ticks, om[i], om[i + 1], load[i], load[i + 1], ang[i]);
        if (rc) { *status = rc; return i; }
        memcpy(xout + (size_t)i * N2, s->x, N2 * sizeof(double));
    }
    return n_samples;
}

int bs_sizes(int *maxm, int *maxnc, int *maxmass, int *maxn, int *maxnd)
{
    *maxm = MAXM; *maxnc = MAXNC; *maxmass = MAXMASS; *maxn = MAXN; *maxnd = MAXND;
    return (int)sizeof(bs_state);
}
