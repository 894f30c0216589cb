/* Low-rank full-contact Newton of the stepping kernel (included by _kernel.c after newton()).
 *
 * While every node is in full contact the end-of-step equations reduce to
 *   rv(v) = [w - Ur^T g_f(y(v)),  um_j + m_j (a_j x1 + psi_j^T (Bu u + fe + sum_i psi_i um_i))] = 0
 * in v = [w, um] (bs_model.friction_rank), with the contact outputs affine in v:
 *   y(v) = yf + Lr w + sum_j Ym_j um_j.
 * Only three outputs of a node enter (delta, delta', s': without tangential springs, inputs_per_node < 3, the
 * slip s is not used) and only the friction input g_f = mu(V) P~ with its tangent entries
 * dg_f/ddelta, dg_f/ddelta', dg_f/ds' (q[0], q[1], q[3] of contact()), so the law is evaluated
 * here node-parallel on those alone: the per-step constants hoisted (1/V0 and Omega r / V0 per
 * node, V0 = max(|Omega| r, min_ref_speed)), no 12-entry tangent rows, branch-free loops over the
 * nodes that gcc vectorises (with the arctangent below for the thesis law (5.5)). */

/* arctangent without branches (Cephes atan, S. L. Moshier, "Methods and Programs for
 * Mathematical Functions", 1989): reduction to |x'| <= 0.66 by atan x = pi/2 + atan(-1/x)
 * (x > tan 3pi/8) or pi/4 + atan((x-1)/(x+1)) (x > 0.66), then atan x' = x' + x' z P(z)/Q(z),
 * z = x'^2, with Moshier's (4,5) rational coefficients; pi/2 and pi/4 carry their low parts.
 * Stated accuracy 2.4e-16 relative peak (Cephes, IEEE, -10..10); measured against numpy's
 * arctan within 1 ulp over 1e-20..1e300 (tests/test_kernel_contact.py). */
static inline double atan_bf(double x)
{
    static const double P0 = -8.750608600031904122785e-1, P1 = -1.615753718733365076637e1,
        P2 = -7.500855792314704667340e1, P3 = -1.228866684490136173410e2,
        P4 = -6.485021904942025371773e1;
    static const double Q0 = 2.485846490142306297962e1, Q1 = 1.650270098316988542046e2,
        Q2 = 4.328810604912902668951e2, Q3 = 4.853903996359136964868e2,
        Q4 = 1.945506571482613964425e2;
    static const double T3P8 = 2.41421356237309504880, MOREBITS = 6.123233995736765886130e-17;
    double a = fabs(x);
    int big = a > T3P8, mid = !big && a > 0.66;
    double num = big ? -1.0 : mid ? a - 1.0 : a, den = big ? a : mid ? a + 1.0 : 1.0;
    double y0 = big ? M_PI / 2 : mid ? M_PI / 4 : 0.0, lo = big ? MOREBITS : mid ? 0.5 * MOREBITS : 0.0;
    double r = num / den, z = r * r;
    double p = (((P0 * z + P1) * z + P2) * z + P3) * z + P4;
    double q = ((((z + Q0) * z + Q1) * z + Q2) * z + Q3) * z + Q4;
    double t = y0 + ((r * (z * p / q) + r) + lo);
    return copysign(t, x);
}

/* mu(V), dmu/dV and d2mu/dV2 at the nc relative velocities V (friction(), node-parallel for the
 * thesis law (5.5): mu = a1 V / den + (2 mu_d / pi) atan(eta V), den = V^4 + alpha V^2 + beta;
 * (V / den)'' = -(V den'' den + 2 den' (den - V den')) / den^3, atan(e)'' = -2 e / (1 + e^2)^2).
 * d2mu: the constant law 0, the other laws NaN (no second derivative: lr_linear_ok declines) */
static void friction_n(int law, const double *p, int nc, const double *V, double *mu, double *dmu, double *d2mu)
{
    if (law != 4) {
        for (int h = 0; h < nc; h++) {
            friction(law, p, V[h], mu + h, dmu + h);
            d2mu[h] = law == 0 ? 0.0 : NAN;
        }
        return;
    }
    double c = 2.0 * p[4] / M_PI;
    for (int h = 0; h < nc; h++) {
        double v = V[h], v2 = v * v, den = v2 * v2 + p[1] * v2 + p[2], ev = p[3] * v, iden = 1.0 / den;
        double d1 = 4.0 * v2 * v + 2.0 * p[1] * v, d2 = 12.0 * v2 + 2.0 * p[1], ie = 1.0 / (1.0 + ev * ev);
        mu[h] = p[0] * v * iden + c * atan_bf(ev);
        dmu[h] = p[0] * (den - v * d1) * (iden * iden) + c * p[3] * ie;
        d2mu[h] = -p[0] * (v * d2 * den + 2.0 * d1 * (den - v * d1)) * (iden * iden * iden)
                  - 2.0 * c * p[3] * p[3] * ev * (ie * ie);
    }
}

/* the length over which the law (5.5) bends: its poles nearest the real V axis, atan(eta V) at
 * +-i / eta and 1 / den near +-i sqrt(beta / alpha); the constant law: none (infinite); others:
 * 0 (no estimate) */
static double law_scale(int law, const double *p)
{
    if (law == 0) return INFINITY;
    if (law != 4) return 0.0;
    double a = 1.0 / p[3], b = sqrt(p[2] / p[1]);
    return a < b ? a : b;
}

/* the per-step data of the reduced solve, node-major (contiguous over the nodes) */
typedef struct {
    int nc, nr, k, nv;
    double iv0[MAXNC], vb[MAXNC];       /* 1 / V0 and Omega r / V0 */
    double ell;                         /* law_scale() */
    double yf[3][MAXNC];                /* free response: delta, delta', s' */
    double Lt[MAXR + MAXMASS][3][MAXNC]; /* y(v) = yf + sum_b Lt[b] v_b (Lr columns, then Ym_j) */
    double Urt[MAXR][MAXNC];            /* Ur^T */
    double cg[MAXMASS][MAXNC];          /* mass rows: aGe + pBu on the friction inputs */
    double cE[MAXMASS][MAXMASS];        /* mass rows: aE + pp */
} lr_ctx;

/* the law at one v: friction inputs g_f and their tangent entries q0 = dg/ddelta,
 * q1 = dg/ddelta', q3 = dg/ds'; corr[h] = 0 exactly when node h is in full contact (no normal
 * correction P - P~ and none in its tangent: the test of contact()'s rows 4, 5) */
typedef struct {
    double g[MAXNC], q0[MAXNC], q1[MAXNC], q3[MAXNC], corr[MAXNC];
    double d[MAXNC], dd[MAXNC], V[MAXNC], Pt[MAXNC], dmu[MAXNC], d2mu[MAXNC]; /* for lr_linear_ok */
    double ds[MAXNC]; /* s' (the slip velocity before its normalisation to V) */
} lr_law;

static void lr_setup(const step_ctx *c, const double *L, lr_ctx *X)
{
    const bs_model *m = c->m;
    int nc = m->n_nodes, nr = m->friction_rank, k = c->k, rows[3] = {0, nc, 3 * nc};
    X->nc = nc; X->nr = nr; X->k = k; X->nv = nr + k;
    X->ell = law_scale(m->law_id, m->law_params);
    for (int h = 0; h < nc; h++) {
        double v0 = fabs(c->om1) * m->radii[h];
        if (v0 < m->min_ref_speed) v0 = m->min_ref_speed;
        X->iv0[h] = 1.0 / v0;
        X->vb[h] = c->om1 * m->radii[h] / v0;
    }
    for (int r = 0; r < 3; r++) {
        memcpy(X->yf[r], c->yf + rows[r], nc * sizeof(double));
        for (int a = 0; a < nr; a++) for (int h = 0; h < nc; h++) X->Lt[a][r][h] = L[(rows[r] + h) * nr + a];
        for (int j = 0; j < k; j++) memcpy(X->Lt[nr + j][r], c->Ym[j] + rows[r], nc * sizeof(double));
    }
    for (int a = 0; a < nr; a++) for (int h = 0; h < nc; h++) X->Urt[a][h] = m->Ur[h * nr + a];
    for (int j = 0; j < k; j++) {
        for (int h = 0; h < nc; h++) X->cg[j][h] = c->aGe[j][h] + c->pBu[j][h];
        for (int i = 0; i < k; i++) X->cE[j][i] = c->aE[j][i] + c->pp[j][i];
    }
}

/* the contact law at the outputs of v (P~ = k_n delta + c_n w delta', w = min(1, delta / onset),
 * as contact_node()) */
static void lr_law_at(const bs_model *m, const lr_ctx *X, const double *v, lr_law *o)
{
    int nc = X->nc, uni = m->unilateral;
    double *d = o->d, *dd = o->dd, *V = o->V, mu[MAXNC], dmu[MAXNC], ion = 1.0 / m->damping_onset;
    double fs = m->friction_scale, on_d = m->damping_onset;
    for (int h = 0; h < nc; h++) { d[h] = X->yf[0][h]; dd[h] = X->yf[1][h]; V[h] = X->yf[2][h]; }
    for (int b = 0; b < X->nv; b++) {
        double vb = v[b];
        for (int h = 0; h < nc; h++) {
            d[h] += X->Lt[b][0][h] * vb; dd[h] += X->Lt[b][1][h] * vb; V[h] += X->Lt[b][2][h] * vb;
        }
    }
    for (int h = 0; h < nc; h++) { o->ds[h] = V[h]; V[h] = X->vb[h] + V[h] * X->iv0[h]; }
    friction_n(m->law_id, m->law_params, nc, V, mu, dmu, o->d2mu);
    for (int h = 0; h < nc; h++) {
        double kn = m->k_normal[h], cn = m->c_normal[h], ddh = dd[h], Plin = kn * d[h] + cn * ddh;
        double dh = m->gap ? d[h] - m->gap[h] : d[h];
        double w = !uni ? 1.0 : dh <= 0.0 ? 0.0 : dh >= on_d ? 1.0 : dh * ion;
        double dw = (uni && dh > 0.0 && dh < on_d) ? ion : 0.0;
        double P = kn * dh + cn * w * ddh;
        int on = !uni || (dh > 0.0 && P > 0.0);
        double Pt = on ? P : 0.0, dPd = on ? kn + cn * dw * ddh : 0.0, dPdd = on ? cn * w : 0.0;
        double mus = mu[h] * fs;
        o->g[h] = mus * Pt;
        o->q0[h] = mus * dPd;
        o->q1[h] = mus * dPdd;
        o->q3[h] = Pt * (dmu[h] * fs) * X->iv0[h];
        o->Pt[h] = Pt;
        o->dmu[h] = dmu[h] * fs;
        o->d2mu[h] *= fs;
        o->corr[h] = fabs(Plin - Pt) + fabs(kn - dPd) + fabs(cn - dPdd);
    }
}

/* residual rv at v for the friction inputs g; returns |rv|^2 */
static double lr_rows(const step_ctx *c, const lr_ctx *X, const double *v, const double *g, double *rv)
{
    const bs_model *m = c->m;
    int nc = X->nc, nr = X->nr, k = X->k;
    double f = 0.0;
    for (int a = 0; a < nr; a++) {
        rv[a] = v[a] - dot(X->Urt[a], g, nc);
        f += rv[a] * rv[a];
    }
    for (int j = 0; j < k; j++) {
        double acc1 = c->axf[j] + c->pf[j] + dot(X->cg[j], g, nc) + dot(X->cE[j], v + nr, k);
        rv[nr + j] = v[nr + j] + m->mass[j] * acc1;
        f += rv[nr + j] * rv[nr + j];
    }
    return f;
}

/* residual rv at v with the law o evaluated there; returns |rv|^2 */
static double lr_residual(const step_ctx *c, const lr_ctx *X, const double *v, lr_law *o, double *rv)
{
    lr_law_at(c->m, X, v, o);
    return lr_rows(c, X, v, o->g, rv);
}

/* D[b] = d g_f / d v_b for the tangent entries q0, q1, q3 (each nc long) */
static void lr_columns(const lr_ctx *X, const double *q0, const double *q1, const double *q3, double (*D)[MAXNC])
{
    for (int b = 0; b < X->nv; b++)
        for (int h = 0; h < X->nc; h++)
            D[b][h] = q0[h] * X->Lt[b][0][h] + q1[h] * X->Lt[b][1][h] + q3[h] * X->Lt[b][2][h];
}

/* D[b] = d g_f / d v_b over the nodes, and the convergence measure: the full equations' contact
 * rows z - g(yf + Ye z) at z = [g_f, 0] to first order, (dg_f/dy) Lr rw = sum_a D[a] rw_a per
 * node, and the mass rows as they are (max over both) */
static double lr_tangent(const lr_ctx *X, const lr_law *o, const double *rv, double (*D)[MAXNC])
{
    int nc = X->nc, nr = X->nr;
    double e[MAXNC] = {0.0}, est = 0.0;
    lr_columns(X, o->q0, o->q1, o->q3, D);
    for (int a = 0; a < nr; a++) for (int h = 0; h < nc; h++) e[h] += D[a][h] * rv[a];
    for (int h = 0; h < nc; h++) if (fabs(e[h]) > est) est = fabs(e[h]);
    for (int j = 0; j < X->k; j++) if (fabs(rv[nr + j]) > est) est = fabs(rv[nr + j]);
    return est;
}

/* Jacobian of rv (row-major nv x nv): rows w: I - Ur^T D; mass rows: I + m_j (cg_j D + cE_j) */
static void lr_jacobian(const step_ctx *c, const lr_ctx *X, double (*D)[MAXNC], double *J)
{
    int nc = X->nc, nr = X->nr, nv = X->nv;
    for (int b = 0; b < nv; b++) {
        for (int a = 0; a < nr; a++) J[a * nv + b] = (a == b ? 1.0 : 0.0) - dot(X->Urt[a], D[b], nc);
        for (int j = 0; j < X->k; j++) {
            double t = dot(X->cg[j], D[b], nc) + (b >= nr ? X->cE[j][b - nr] : 0.0);
            J[(nr + j) * nv + b] = (nr + j == b ? 1.0 : 0.0) + c->m->mass[j] * t;
        }
    }
}

/* d = J^-1 r (nv x nv, row-major; J overwritten); rank 2 without masses (the pin tip's
 * translation and rocking) by Cramer's rule, otherwise LU; returns 0 if J is singular */
static int lr_solve(double *J, int *piv, const double *r, double *d, int nv)
{
    if (nv == 2) {
        double det = J[0] * J[3] - J[1] * J[2];
        if (det == 0.0 || !isfinite(det)) return 0;
        d[0] = (J[3] * r[0] - J[1] * r[1]) / det;
        d[1] = (J[0] * r[1] - J[2] * r[0]) / det;
        return 1;
    }
    if (!lu_factor(J, piv, nv)) return 0;
    memcpy(d, r, nv * sizeof(double));
    lu_solve(J, piv, d, nv);
    return 1;
}

/* Is the Newton step v -> v - dv final without evaluating the law there? At z_f = gl, the law
 * linearised at v (gl = g - D dv), the reduced equations hold exactly (they are linear in z_f and
 * um and the step solves their linearisation), and the full residual z - g(yf + Ye z) is the
 * Taylor remainder of the law at each node, g(V + dV, P + dP) - gl, to second order
 *   rho = |mu''/2 P~ dV^2 + mu' dV dP|   (g = mu(V) P~, P~ = k_n delta + c_n delta' in full contact).
 * Accepted when rho <= newton_tol / 10 at every node, the node stays in full contact, and
 * |dV| <= 1e-3 R, R = max(|V|, law_scale) (a lower bound of the distance to the law's poles):
 * by Cauchy's estimate on the disc of radius R / 2 the terms beyond the second then stay below
 * (2e-3)^3 ~ 1e-8 of the size of mu P~ there (~ 1 N: 1e-8 N, 1 % of newton_tol). */
static int lr_linear_ok(const bs_model *m, const lr_ctx *X, const lr_law *o, const double *dv,
                        double (*D)[MAXNC], double *gl)
{
    if (!(X->ell > 0.0)) return 0;
    int nc = X->nc, bad = 0;
    double Dd[MAXNC] = {0.0}, Ddd[MAXNC] = {0.0}, Ds[MAXNC] = {0.0}, Dg[MAXNC] = {0.0};
    double lim = 0.1 * m->newton_tol, onset = m->unilateral ? m->damping_onset : -INFINITY;
    for (int b = 0; b < X->nv; b++)
        for (int h = 0; h < nc; h++) {
            Dd[h] -= X->Lt[b][0][h] * dv[b]; Ddd[h] -= X->Lt[b][1][h] * dv[b];
            Ds[h] -= X->Lt[b][2][h] * dv[b]; Dg[h] -= D[b][h] * dv[b];
        }
    for (int h = 0; h < nc; h++) {
        double dV = Ds[h] * X->iv0[h], dP = m->k_normal[h] * Dd[h] + m->c_normal[h] * Ddd[h];
        double dn = o->d[h] + Dd[h] - (m->gap ? m->gap[h] : 0.0);
        double Pn = m->k_normal[h] * dn + m->c_normal[h] * (o->dd[h] + Ddd[h]);
        double rho = fabs(0.5 * o->d2mu[h] * o->Pt[h] * dV * dV + o->dmu[h] * dV * dP);
        double R = fabs(o->V[h]) > X->ell ? fabs(o->V[h]) : X->ell;
        bad += !(rho <= lim && fabs(dV) <= 1e-3 * R && dn >= onset && (Pn > 0.0 || !m->unilateral));
        gl[h] = o->g[h] + Dg[h];
    }
    return bad == 0;
}

/* Start from the last law evaluation (bs_state.lin_*: outputs y*, inputs g*, tangent q*,
 * unknowns v*): one Newton step of this step's equations with the law replaced by its tangent
 * there, g ~ g* + q* (y(v) - y*), v = v* - J*^-1 rv_lin(v*). No law evaluation; it follows the
 * stiff response of the contact to the change of the free outputs, where the linear
 * extrapolation of the forces amplifies the step-to-step alternation of the trapezoidal forces
 * near stick. v untouched if J* is singular. */
static void lr_linear_start(const step_ctx *c, const lr_ctx *X, double *v)
{
    const bs_state *s = c->s;
    int nc = X->nc, nv = X->nv, piv[MAXR + MAXMASS];
    const double *ys = s->lin_outputs, *qs = s->lin_tangent, *vs = s->lin_unknowns;
    double gl[MAXNC], rv[MAXR + MAXMASS], d[MAXR + MAXMASS], J[(MAXR + MAXMASS) * (MAXR + MAXMASS)];
    double D[MAXR + MAXMASS][MAXNC];
    for (int h = 0; h < nc; h++) {
        double y3[3] = {X->yf[0][h], X->yf[1][h], X->yf[2][h]};
        for (int b = 0; b < nv; b++)
            for (int r = 0; r < 3; r++) y3[r] += X->Lt[b][r][h] * vs[b];
        gl[h] = s->lin_inputs[h] + qs[h] * (y3[0] - ys[h]) + qs[nc + h] * (y3[1] - ys[nc + h])
                + qs[2 * nc + h] * (y3[2] - ys[2 * nc + h]);
    }
    lr_rows(c, X, vs, gl, rv);
    lr_columns(X, qs, qs + nc, qs + 2 * nc, D);
    lr_jacobian(c, X, D, J);
    if (!lr_solve(J, piv, rv, d, nv)) return;
    for (int b = 0; b < nv; b++) v[b] = vs[b] - d[b];
}

/* keep the law evaluation o at v for the next step's start (lr_linear_start) */
static void lr_keep(bs_state *s, const lr_law *o, const double *v, int nc, int nv)
{
    memcpy(s->lin_outputs, o->d, nc * sizeof(double));
    memcpy(s->lin_outputs + nc, o->dd, nc * sizeof(double));
    memcpy(s->lin_outputs + 2 * nc, o->ds, nc * sizeof(double));
    memcpy(s->lin_inputs, o->g, nc * sizeof(double));
    memcpy(s->lin_tangent, o->q0, nc * sizeof(double));
    memcpy(s->lin_tangent + nc, o->q1, nc * sizeof(double));
    memcpy(s->lin_tangent + 2 * nc, o->q3, nc * sizeof(double));
    memcpy(s->lin_unknowns, v, nv * sizeof(double));
    s->lin_ok = 1;
}

/* Newton on the reduced end-of-step equations in v = [w, um], z in/out (full inputs: the
 * predictor in, [g_f(y(v)), 0, um] out). Fresh Jacobian every iteration, backtracking on |rv|^2.
 * Converged when the full residual is below newton_tol (lr_tangent). Returns 0 when it does not
 * converge or a node is not in full contact at the solution (the full equations are then solved). */
static int newton_lr(const step_ctx *c, const double *L, double *z)
{
    const bs_model *m = c->m;
    enum { MV = MAXR + MAXMASS };
    lr_ctx X;
    lr_setup(c, L, &X);
    int nc = X.nc, nr = X.nr, k = X.k, nv = X.nv, mc = c->mc, piv[MV], ok = 0;
    double v[MV], vt[MV], rv[MV], rvt[MV], d[MV], J[MV * MV], D[MV][MAXNC];
    lr_law A, B, *o = &A, *ot = &B;
    double gl[MAXNC];
    int lin = 0;
    for (int a = 0; a < nr; a++) {
        double t = 0.0;
        for (int h = 0; h < nc; h++) t += X.Urt[a][h] * z[h];
        v[a] = t;
    }
    for (int j = 0; j < k; j++) v[nr + j] = z[mc + j];
    if (m->lin_start && c->s->lin_ok) lr_linear_start(c, &X, v);
    c->s->lin_ok = 0;
    double f = lr_residual(c, &X, v, o, rv);
    double vo[MV]; /* where o was evaluated */
    for (int it = 0; it < m->max_newton && isfinite(f); it++) {
        c->s->newton_iters++;
        double est = lr_tangent(&X, o, rv, D);
        if (est <= m->newton_tol) { ok = 1; break; }
        lr_jacobian(c, &X, D, J);
        if (!lr_solve(J, piv, rv, d, nv)) return 0;
        /* the remainder after the step is second order in est: only near convergence is the
           test worth its cost (est1 / est0^2 stayed below 1.3 / N over the tuned limit cycle) */
        if (est <= 1e3 * m->newton_tol && (lin = lr_linear_ok(m, &X, o, d, D, gl))) {
            memcpy(vo, v, nv * sizeof(double));
            for (int a = 0; a < nv; a++) v[a] -= d[a];
            ok = 1;
            break;
        }
        double lam = 1.0, ft = INFINITY;
        for (; lam > 1e-4; lam *= 0.5) { /* backtracking (Armijo on |rv|^2) */
            for (int a = 0; a < nv; a++) vt[a] = v[a] - lam * d[a];
            ft = lr_residual(c, &X, vt, ot, rvt);
            if (ft < (1.0 - 2e-4 * lam) * f) break;
        }
        if (!(ft < f)) return 0;
        memcpy(v, vt, nv * sizeof(double));
        memcpy(rv, rvt, nv * sizeof(double));
        lr_law *sw = o; o = ot; ot = sw;
        f = ft;
    }
    if (!ok) return 0;
    if (m->inputs_per_node > 1 && !lin) for (int h = 0; h < nc; h++) if (o->corr[h] != 0.0) return 0; /* full contact */
    lr_keep(c->s, o, lin ? vo : v, nc, nv);
    for (int h = 0; h < nc; h++) z[h] = lin ? gl[h] : o->g[h];
    if (m->inputs_per_node > 1) for (int h = 0; h < nc; h++) z[nc + h] = 0.0;
    for (int j = 0; j < k; j++) z[mc + j] = v[nr + j];
    return 1;
}

/* test hooks (tests/test_kernel_contact.py): the node-parallel law and the arctangent */
void bs_friction_n(int law, const double *p, int k, const double *v, double *mu, double *dmu, double *d2mu)
{
    friction_n(law, p, k, v, mu, dmu, d2mu);
}

void bs_atan(int k, const double *x, double *y)
{
    for (int i = 0; i < k; i++) y[i] = atan_bf(x[i]);
}
