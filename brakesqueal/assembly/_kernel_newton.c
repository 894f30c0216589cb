/* _kernel_newton.c - part of _kernel.c (the nodal contact law and the Newton iteration of one step); compiled as part of it (#include there), not on
 * its own: it uses the structures and helpers declared before its #include. */

/* One node's contact law: normal force P~ (zero out of contact), its derivatives, and the
 * friction coefficient mu(V) and dmu/dV at the relative velocity V = (Omega r + s') / V0 (0 out
 * of contact, where they multiply P~ = 0: the law is not evaluated there).
 * The damper share w = min(1, delta / onset) keeps the unilateral law continuous at landing. */
typedef struct { double Plin, Pt, dPd, dPdd, mu, dmu, v0; int on; } node_law;

static node_law contact_node(const bs_model *m, int h, double d, double dd, double ds, double om, const int *frozen)
{
    node_law q;
    double w = 1.0, dw = 0.0;
    q.Plin = m->k_normal[h] * d + m->c_normal[h] * dd;  /* the linear spring-damper of A */
    if (m->gap) d -= m->gap[h];
    if (m->unilateral) {
        w = d <= 0.0 ? 0.0 : d >= m->damping_onset ? 1.0 : d / m->damping_onset;
        dw = (d > 0.0 && d < m->damping_onset) ? 1.0 / m->damping_onset : 0.0;
    }
    double P = m->k_normal[h] * d + m->c_normal[h] * w * dd;
    q.on = m->unilateral ? (frozen ? frozen[h] : (d > 0.0) && (P > 0.0)) : 1;
    q.Pt = q.on ? P : 0.0;
    q.dPd = m->k_normal[h] + m->c_normal[h] * dw * dd;
    q.dPdd = m->c_normal[h] * w;
    q.v0 = fabs(om) * m->radii[h];
    if (q.v0 < m->min_ref_speed) q.v0 = m->min_ref_speed;
    q.mu = q.dmu = 0.0; /* out of contact friction has no force and no tangent (P~ = 0) */
    if (q.on) friction(m->law_id, m->law_params, (om * m->radii[h] + ds) / q.v0, &q.mu, &q.dmu);
    q.mu *= m->friction_scale; q.dmu *= m->friction_scale;
    return q;
}

/* contact inputs g(y) and d g / d y (per node: 3 outputs x 4 inputs delta, delta', s, s') */
static void contact(const bs_model *m, const double *y, double om, double *g, double *dg, const int *frozen)
{
    int nc = m->n_nodes;
    for (int h = 0; h < nc; h++) {
        double d = y[h], dd = y[nc + h], s = y[2 * nc + h], ds = y[3 * nc + h];
        node_law q = contact_node(m, h, d, dd, ds, om, frozen);
        double T = m->k_tangential[h] * s + m->c_tangential[h] * ds;
        double *row = dg + (size_t)h * 12;
        memset(row, 0, 12 * sizeof(double));
        g[h] = q.mu * q.Pt;
        row[0] = q.on ? q.mu * q.dPd : 0.0;
        row[1] = q.on ? q.mu * q.dPdd : 0.0;
        row[3] = q.Pt * q.dmu / q.v0;
        if (m->inputs_per_node > 1) { /* the linear spring-damper of A minus the law's force */
            g[nc + h] = q.Plin - q.Pt;
            row[4] = m->k_normal[h] - (q.on ? q.dPd : 0.0);
            row[5] = m->c_normal[h] - (q.on ? q.dPdd : 0.0);
        }
        if (m->inputs_per_node > 2) {
            g[2 * nc + h] = q.on ? 0.0 : T;
            row[10] = q.on ? 0.0 : m->k_tangential[h];
            row[11] = q.on ? 0.0 : m->c_tangential[h];
        }
    }
}

/* what the Newton iteration of one step needs (built by try_step) */
typedef struct {
    const bs_model *m; bs_state *s;
    int mc, k, mt, ny;
    double om1;
    const double *Ye, *YeT, *yf;
    double (*Ym)[4 * MAXNC];
    const double *axf, *pf;
    double (*aGe)[MAXM], (*pBu)[MAXM], (*aE)[MAXMASS], (*pp)[MAXMASS];
    const int *frozen;  /* contact status held over the step (NULL: from the state) */
} step_ctx;

/* contact outputs y = [delta, delta', s, s'] at the end of the step for end inputs z (without
 * tangential springs, inputs_per_node < 3, the displacements s are not used: their rows are skipped) */
static void outputs_at(const step_ctx *c, const double *z, double *y)
{
    int nc = c->m->n_nodes, ny = c->ny;
    memcpy(y, c->yf, ny * sizeof(double));
    if (c->m->inputs_per_node > 2) gemv_ld(c->YeT, ny, z, y, ny, c->mc);
    else {
        gemv_ld(c->YeT, ny, z, y, 2 * nc, c->mc);
        gemv_ld(c->YeT + 3 * nc, ny, z, y + 3 * nc, nc, c->mc);
    }
    for (int j = 0; j < c->k; j++) for (int i = 0; i < ny; i++) y[i] += c->Ym[j][i] * z[c->mc + j];
}

/* residual r(z) of the end-of-step equations; returns max |r| [N]. dg (12 nc) receives the
 * contact tangent at z, from which assemble() builds the Jacobian without a second evaluation */
static double residual(const step_ctx *c, const double *z, double *r, double *dg)
{
    const bs_model *m = c->m;
    int nc = m->n_nodes, mc = c->mc, k = c->k, mt = c->mt;
    double y[4 * MAXNC], g[MAXM];
    outputs_at(c, z, y);
    contact(m, y, c->om1, g, dg, c->frozen);
    for (int b = 0; b < m->inputs_per_node; b++) /* contact rows: z_c - g(y(z)) */
        for (int h2 = 0; h2 < nc; h2++) r[b * nc + h2] = z[b * nc + h2] - g[b * nc + h2];
    /* mass rows: um_j + m_j (a_j x1 + psi_j^T (Bu u + fe + sum_i psi_i um_i)) = 0 */
    for (int j = 0; j < k; j++) {
        double acc1 = c->axf[j] + c->pf[j];
        for (int col = 0; col < mc; col++) acc1 += (c->aGe[j][col] + c->pBu[j][col]) * z[col];
        for (int i2 = 0; i2 < k; i2++) acc1 += (c->aE[j][i2] + c->pp[j][i2]) * z[mc + i2];
        r[mc + j] = z[mc + j] + m->mass[j] * acc1;
    }
    double rmax = 0.0;
    for (int i = 0; i < mt; i++) if (fabs(r[i]) > rmax || !isfinite(r[i])) rmax = isfinite(r[i]) ? fabs(r[i]) : INFINITY;
    return rmax;
}

/* Jacobian of the residual from the contact tangent dg (unit rows marked) */
static void assemble(const step_ctx *c, const double *dg, newton_mat *W)
{
    const bs_model *m = c->m;
    int nc = m->n_nodes, mc = c->mc, k = c->k, mt = c->mt;
    double *J = W->jacobian;
    memset(J, 0, (size_t)mt * mt * sizeof(double));
    for (int b = 0; b < m->inputs_per_node; b++) {
        for (int h2 = 0; h2 < nc; h2++) {
            int row = b * nc + h2;
            const double *d = dg + (size_t)h2 * 12 + 4 * b;
            J[row * mt + row] = 1.0;
            W->unit_row[row] = 1;
            for (int q = 0; q < 4; q++) {
                if (d[q] == 0.0) continue;
                W->unit_row[row] = 0;
                const double *yrow = c->Ye + (size_t)(q * nc + h2) * mc;
                for (int col = 0; col < mc; col++) J[row * mt + col] -= d[q] * yrow[col];
                for (int j = 0; j < k; j++) J[row * mt + mc + j] -= d[q] * c->Ym[j][q * nc + h2];
            }
        }
    }
    for (int j = 0; j < k; j++) {
        int row = mc + j;
        double mj = m->mass[j];
        for (int col = 0; col < mc; col++) J[row * mt + col] = mj * (c->aGe[j][col] + c->pBu[j][col]);
        for (int i2 = 0; i2 < k; i2++) J[row * mt + mc + i2] = mj * (c->aE[j][i2] + c->pp[j][i2]);
        J[row * mt + row] += 1.0;
        W->unit_row[row] = 0;
    }
}

static double norm2(const double *r, int n)
{
    double s = 0.0;
    for (int i = 0; i < n; i++) s += r[i] * r[i];
    return s;
}

static int factor(newton_mat *w)
{
    int mt = w->n_unknowns;
    w->n_active = w->n_trivial = 0;
    for (int i = 0; i < mt; i++) {
        if (w->unit_row[i]) w->trivial[w->n_trivial++] = i; else w->active[w->n_active++] = i;
    }
    int na = w->n_active;
    for (int a = 0; a < na; a++)
        for (int b = 0; b < na; b++) w->lu_active[a * na + b] = w->jacobian[(size_t)w->active[a] * mt + w->active[b]];
    return na == 0 || lu_factor(w->lu_active, w->pivots, na);
}

/* d = J^-1 r with the trivial rows first: d_t = r_t, J_aa d_a = r_a - J_at d_t */
static void solve(const newton_mat *w, const double *r, double *d)
{
    int mt = w->n_unknowns, na = w->n_active;
    double b[MAXM];
    for (int t = 0; t < w->n_trivial; t++) d[w->trivial[t]] = r[w->trivial[t]];
    for (int a = 0; a < na; a++) {
        const double *row = w->jacobian + (size_t)w->active[a] * mt;
        double s = r[w->active[a]];
        for (int t = 0; t < w->n_trivial; t++) s -= row[w->trivial[t]] * d[w->trivial[t]];
        b[a] = s;
    }
    if (na) lu_solve(w->lu_active, w->pivots, b, na);
    for (int a = 0; a < na; a++) d[w->active[a]] = b[a];
}

/* fresh Jacobian from the contact tangent dg at z and its factorisation, tagged with the level */
static int refresh(const step_ctx *c, newton_mat *W, const double *dg, int tag)
{
    W->n_unknowns = c->mt;
    assemble(c, dg, W);
    W->valid = factor(W);
    W->level = tag;
    return W->valid;
}

/* Newton on the end-of-step equations, z in/out; returns 1 when max |r| <= newton_tol.
 * Chord iterations, from the last step's matrix when it was built at the same level (`tag`;
 * -1: the held-input or frozen-status equations, never reused; the factorised Jacobian is kept
 * while the residual falls by chord_factor per iteration); otherwise a fresh Jacobian and
 * backtracking on |r|^2 (the merit function for which the Newton direction is a descent
 * direction). A fresh Jacobian is assembled from the tangent of the residual already evaluated
 * at z (dg of z and of the trial point are kept side by side). */
static int newton(const step_ctx *c, double *z, int tag)
{
    const bs_model *m = c->m;
    int mt = c->mt, fresh = 0;
    double r[MAXM], d[MAXM], zt[MAXM], rt[MAXM], rn, dgA[12 * MAXNC], dgB[12 * MAXNC];
    double *dg = dgA, *dgt = dgB;
    newton_mat *W = &c->s->newton_matrix;
    rn = residual(c, z, r, dg);
    if (!(tag >= 0 && W->valid && W->level == tag && W->n_unknowns == mt)) { /* not the last step's matrix */
        if (!refresh(c, W, dg, tag)) return 0;
        fresh = 1;
    }
    double f = norm2(r, mt);
    for (int it = 0; it < m->max_newton && isfinite(rn); it++) {
        c->s->newton_iters++;
        if (rn <= m->newton_tol) return 1;
        solve(W, r, d);
        for (int i = 0; i < mt; i++) zt[i] = z[i] - d[i];
        double rtn = residual(c, zt, rt, dgt), ft = norm2(rt, mt);
        if (!(ft < f)) {
            if (!fresh) { /* stale Jacobian: refresh at z and try again */
                if (!refresh(c, W, dg, tag)) return 0;
                fresh = 1;
                continue;
            }
            double lam = 0.5; /* backtracking (Armijo on |r|^2: d f = -2 lam f along d) */
            for (; lam > 1e-4; lam *= 0.5) {
                for (int i = 0; i < mt; i++) zt[i] = z[i] - lam * d[i];
                rtn = residual(c, zt, rt, dgt);
                ft = norm2(rt, mt);
                if (ft < (1.0 - 2e-4 * lam) * f) break;
            }
            if (!(ft < f)) return 0;
        }
        int slow = ft > m->chord_factor * m->chord_factor * f;
        memcpy(z, zt, mt * sizeof(double));
        memcpy(r, rt, mt * sizeof(double));
        double *sw = dg; dg = dgt; dgt = sw;
        rn = rtn;
        f = ft;
        fresh = 0;
        if (slow && rn > m->newton_tol) { /* contraction below 1/chord_factor: fresh Jacobian at z */
            if (!refresh(c, W, dg, tag)) return 0;
            fresh = 1;
        }
    }
    return rn <= m->newton_tol;
}
