/* Stepping kernel of the pin-on-disc model (thesis eq. 5.3): exact first-order-hold
 * stepping of the linear modal part, implicit solve of the nodal contact and friction
 * forces and of the mistuning masses' point forces at the end of each step.
 *
 * x' = A x + B (Bu u + f),  x = [q, q'],  B = [0; I]  (mass-normalised modes, M = I)
 * A holds disc + pin + the linear contact springs and dampers (k_n, c_n, k_t, c_t);
 * u are the nodal inputs [mu P~ (friction), P - P~ (normal force removed where a node
 * is out of contact), T - T~ (tangential force removed there)], Bu their modal forces
 * (Bu_f its friction columns), f modal forces (static load N phi_load, mistuning masses,
 * rotation residual). The contact outputs are y = Cy x = [Wn q, Wn q', Vt q, Vt q']
 * (compressions delta, their rates, slips s, their rates). Over a step h, with inputs
 * linear in time:  x1 = Phi x0 + Gs g0 + Ge g1  (g = Bu u + f; Phi = exp(A h),
 * Gs = Gamma0 - Gamma1/h, Ge = Gamma1/h, Gamma0 = Gs + Ge: the inputs held at their end value).
 * The end inputs solve  u1 = g(Cy x1)  (Newton, analytic tangent) together with the mass
 * equations  um_j = -m_j d2/dt2 w(r_j, theta_j(t))  (eqs. C.5-C.7 written as a point
 * force). Step size h0 / 2^k chosen by the difference between the corrector and a
 * linear extrapolation of the inputs (an estimate of the FOH error). The fields of the
 * structures are named by these symbols (_kernel_structs.h): GeBu = Ge Bu, CyGeBu = Cy Ge Bu.
 *
 * Built by brakesqueal.assembly.kernel with the system C compiler; no Python calls.
 */
#include <math.h>
#include <string.h>
#include <stdint.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

#include "_kernel_structs.h"  /* sizes; bs_model, newton_mat, bs_state (mirrored by kernel.py) */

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

/* y = [Wn q, Wn q', Vt q, Vt q'] (Vt q only with tangential springs, inputs_per_node > 2; else zero) */
static void outputs(const bs_model *m, const double *x, double *y)
{
    int n = m->n_modes, nc = m->n_nodes;
    gemv_t(m->Wn_cm, x, y, nc, n, 0);
    gemv_t(m->Wn_cm, x + n, y + nc, nc, n, 0);
    if (m->inputs_per_node > 2) gemv_t(m->Vt_cm, x, y + 2 * nc, nc, n, 0);
    else memset(y + 2 * nc, 0, nc * sizeof(double));
    gemv_t(m->Vt_cm, x + n, y + 3 * nc, nc, n, 0);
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
    int nd = m->n_disc_modes;
    gr->dense = 0;
    for (int i = 0; i < nd; i++) {
        gr->cnt[i] = 0;
        for (int l = 0; l < nd; l++) {
            double Gil = m->G_pair[(size_t)i * nd + l];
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
    int nd = m->n_disc_modes, n = m->n_modes;
    double dw = om - m->omega_ref, d2 = om * om - m->omega_ref * m->omega_ref;
    for (int i = 0; i < nd; i++) {
        double sum = 0.0;
        int cnt = gr->dense ? nd : gr->cnt[i];
        for (int e = 0; e < cnt; e++) {
            int l = gr->dense ? e : gr->col[i][e];
            double Gil = gr->dense ? m->G_pair[(size_t)i * nd + l] : gr->val[i][e];
            if (Gil == 0.0) continue;
            /* C: 2 om G;  K: acc G + om D G */
            sum += 2.0 * dw * Gil * x[n + l] + (acc * Gil + dw * m->two_zeta_omega[i] * Gil) * x[l];
        }
        f[i] = -(sum - d2 * (double)(m->mode_diameters[i] * m->mode_diameters[i]) * x[i]);
    }
}

/* what advance (bs_advance, bs_run's status) ends in; kernel.AdvanceStatus has the same values */
enum advance_status {
    ADVANCE_DONE = 0,         /* the interval is done */
    ADVANCE_NO_SOLUTION = 1,  /* the contact equations have no solution even at the smallest step */
    ADVANCE_DIVERGED = 2      /* non-finite state (the state is that before the step) */
};

/* Advance by `ticks` smallest steps (h_min each) to the end of an interval over which the
 * speed goes linearly om0 -> om1 and the load N0 -> N1; ang0: rotation angle at the start.
 * Returns an advance_status (the Python side: kernel.AdvanceStatus). */
static int advance(const bs_model *m, const g_rows *gr, bs_state *s, int64_t ticks, double om0, double om1,
                   double N0, double N1, double ang0)
{
    int n = m->n_modes, N2 = 2 * n, mt = m->inputs_per_node * m->n_nodes + m->n_masses;
    double span = ticks * m->h_min, acc = span > 0 ? (om1 - om0) / span : 0.0;
    double t0 = s->t, xnew[2 * MAXN], unew[MAXM];
    int64_t done = 0;
    while (done < ticks) {
        int lev = s->level;
        int64_t left = ticks - done;
        while ((1LL << (m->n_levels - 1 - lev)) > left) lev++;
        int64_t w = 1LL << (m->n_levels - 1 - lev);
        double tau0 = done * m->h_min, tau1 = (done + w) * m->h_min;
        double omA = om0 + acc * tau0, omB = om0 + acc * tau1;
        double ang1 = ang0 + om0 * tau1 + 0.5 * acc * tau1 * tau1;
        double NA = N0 + (N1 - N0) * (span > 0 ? tau0 / span : 0.0);
        double NB = N0 + (N1 - N0) * (span > 0 ? tau1 / span : 0.0);
        int modal = m->modal && m->omega_ref == omA && acc == 0.0;
        if (modal) sync_xi(m, s);
        else sync_x(m, s);
        if (m->omega_ref != omA || acc != 0.0) rotation_residual(m, gr, s->x, omA, acc, s->rotation_force);
        else memset(s->rotation_force, 0, m->n_disc_modes * sizeof(double));
        (void)omB;
        double err = 0.0;
        int res = try_step(m, s, lev, omB, acc, ang1, NA, NB, xnew, unew, &err, 0, modal);
        if (res == STEP_NO_SOLUTION) { /* the trapezoidal equations have no solution even at the smallest step:
                          one step with the inputs held at their end value (sustained stick) */
            s->held_input_steps++;
            sync_x(m, s);
            modal = 0;
            res = try_step(m, s, lev, omB, acc, ang1, NA, NB, xnew, unew, &err, 1, 0);
            if (res == STEP_NO_SOLUTION || res == STEP_ERROR_TOO_LARGE) return ADVANCE_NO_SOLUTION;
        }
        if (res == STEP_ERROR_TOO_LARGE || res == STEP_NEWTON_FAILED) {
            /* error: shrink by the levels the error asks for (h ~ err^(-1/3)), at least one,
               down to accept_level; Newton failure: one level, down to the smallest step */
            int down = 1, floor = res == STEP_NEWTON_FAILED ? m->n_levels - 1 : m->accept_level;
            if (res == STEP_ERROR_TOO_LARGE && err > 1.0) { double f = cbrt(err) / 0.9; while (down < 4 && (double)(1 << down) < f) down++; }
            s->rejected++;
            s->level = lev + down < floor ? lev + down : floor;
            s->calm = 0;
            continue;
        }
        for (int i = 0; i < N2; i++) if (!isfinite(xnew[i])) { sync_x(m, s); return ADVANCE_DIVERGED; }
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
    return ADVANCE_DONE;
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
 * Returns the number of intervals done (< n_samples on failure; then *status is the
 * advance_status that stopped it). */
int64_t bs_run(const bs_model *m, bs_state *s, int64_t n_samples, int64_t ticks, const double *om,
               const double *load, const double *ang, double *xout, int *status)
{
    int N2 = 2 * m->n_modes;
    g_rows gr;
    g_sparse(m, &gr);
    *status = ADVANCE_DONE;
    for (int64_t i = 0; i < n_samples; i++) {
        int rc = advance(m, &gr, s, ticks, om[i], om[i + 1], load[i], load[i + 1], ang[i]);
        if (rc != ADVANCE_DONE) { *status = rc; return i; }
        memcpy(xout + (size_t)i * N2, s->x, N2 * sizeof(double));
    }
    return n_samples;
}

int bs_sizes(int *maxm, int *maxnc, int *maxmass, int *maxn, int *maxnd)
{
    *maxm = MAXM; *maxnc = MAXNC; *maxmass = MAXMASS; *maxn = MAXN; *maxnd = MAXND;
    return (int)sizeof(bs_state);
}

#include "_kernel_layout.c"  /* bs_layout: offsets and sizes of the mirrored structures */
