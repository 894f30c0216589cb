/* _kernel_step.c - part of _kernel.c (one step of the stepper: free state, end inputs, error estimate, end state); compiled as part of it (#include there), not on
 * its own: it uses the structures and helpers declared before its #include. */

/* y = Cy x from the modal state: t = Cm xi holds the factored outputs [Rn q, Rn q', Rv q'] (and
 * Rv q after them with tangential springs, inputs_per_node > 2; without, the displacements s are not used:
 * zero); the nodal outputs are delta = Un t_1, delta' = Un t_2, s' = Uv t_3 (bs_model.rank_normal) */
static void expand(const double *U, int r, const double *t, double *y, int nc)
{
    for (int h = 0; h < nc; h++) {
        double v = 0.0;
        for (int a = 0; a < r; a++) v += U[h * r + a] * t[a];
        y[h] = v;
    }
}

static void outputs_m(const bs_model *m, const double *xi, double *y)
{
    int nc = m->n_nodes, rn = m->rank_normal, rv = m->rank_tangential, N2 = 2 * m->n_modes;
    int rows = 2 * rn + (m->inputs_per_node > 2 ? 2 : 1) * rv;
    double t[4 * MAXNC];
    gemv_t(m->C_modal, xi, t, rows, N2, 0);
    expand(m->Un, rn, t, y, nc);
    expand(m->Un, rn, t + rn, y + nc, nc);
    expand(m->Uv, rv, t + 2 * rn, y + 3 * nc, nc);
    if (m->inputs_per_node > 2) expand(m->Uv, rv, t + 2 * rn + rv, y + 2 * nc, nc);
    else memset(y + 2 * nc, 0, nc * sizeof(double));
}

/* xf = Phi xi for the block-diagonal Phi of the modal basis */
static void block_phi(const double *Lam, const double *xi, double *xf, int N2)
{
    for (int p = 0; p < N2; p += 2) {
        const double *b = Lam + 2 * p;
        xf[p] = b[0] * xi[p] + b[1] * xi[p + 1];
        xf[p + 1] = b[2] * xi[p] + b[3] * xi[p + 1];
    }
}

/* keep x and xi in step: the physical state current / the modal state current */
static void sync_x(const bs_model *m, bs_state *s)
{
    if (s->x_stale) { gemv_t(m->T, s->xi, s->x, 2 * m->n_modes, 2 * m->n_modes, 0); s->x_stale = 0; }
}

static void sync_xi(const bs_model *m, bs_state *s)
{
    if (!s->xi_ok) { gemv_t(m->T_inv, s->x, s->xi, 2 * m->n_modes, 2 * m->n_modes, 0); s->xi_ok = 1; }
}

/* what try_step ends in (advance acts on each) */
enum step_status {
    STEP_NO_SOLUTION = -1,     /* Newton failed at the smallest step */
    STEP_ERROR_TOO_LARGE = 0,  /* solved, the error estimate asks for a smaller step */
    STEP_ACCEPTED = 1,         /* xnew, unew hold the end of the step */
    STEP_NEWTON_FAILED = 2     /* Newton failed above the smallest step: halve */
};

/* the end inputs z of a step by Newton: the low-rank start where every node is in full contact
   at the start, then the full Newton from the predictor, from the last step's inputs, and at the
   smallest step with the contact status of the step's start held; 1 if solved */
static int solve_end_inputs(step_ctx *c, int lev, int euler, int modal, double *z, const double *zpred)
{
    const bs_model *m = c->m;
    bs_state *s = c->s;
    int nc = m->n_nodes, mc = c->mc, mt = c->mt, ny = c->ny;
    int tag = euler ? -1 : lev;  /* the held-input equations have their own matrix */
    int ok = 0;
    if (m->friction_rank > 0 && !euler && m->inputs_per_node <= 2) { /* every node in full contact at the start */
        int full = 1;
        for (int h2 = nc; h2 < mc; h2++) if (s->u[h2] != 0.0) full = 0;
        if (full) ok = newton_lr(c, m->Lr + (size_t)lev * ny * m->friction_rank, z);
        else s->lin_ok = 0; /* the last reduced solution is from before the nodes left the disc */
        if (!ok) memcpy(z, zpred, mt * sizeof(double));
    } else s->lin_ok = 0;
    if (!ok) ok = newton(c, z, tag);
    if (!ok && s->has_prev) { /* second start: the inputs of the last step */
        memcpy(z, s->u, mt * sizeof(double));
        ok = newton(c, z, tag);
    }
    if (!ok && m->unilateral && lev == m->n_levels - 1) {
        /* a node switching within the smallest step (a landing: the damper force jumps from 0 to
           c_n delta'): hold the contact status of the start of the step over it */
        int frozen[MAXNC];
        double y0[4 * MAXNC];
        if (modal) outputs_m(m, s->xi, y0);
        else outputs(m, s->x, y0);
        for (int h2 = 0; h2 < nc; h2++) {
            double d0 = m->gap ? y0[h2] - m->gap[h2] : y0[h2];
            double w0 = d0 >= m->damping_onset ? 1.0 : d0 / m->damping_onset;
            double P0 = m->k_normal[h2] * d0 + m->c_normal[h2] * w0 * y0[nc + h2];
            frozen[h2] = d0 > 0.0 && P0 > 0.0;
        }
        c->frozen = frozen;
        memcpy(z, s->u, mt * sizeof(double));
        ok = newton(c, z, -1);
        c->frozen = NULL;
    }
    return ok;
}

/* error estimate on the nodal forces: distance of the corrector z from the predictor, relative
   to atol + rtol |z|; for smooth inputs the extrapolation misses by h^2 u'' and the linear (FOH)
   input by at most h^2 u'' / 8 over the step (0 without a previous step) */
static double step_error(const bs_model *m, const bs_state *s, const double *z, const double *zpred, int mt)
{
    double err = 0.0;
    if (s->has_prev) {
        for (int c = 0; c < mt; c++) {
            double e = fabs(z[c] - zpred[c]) / (m->atol + m->rtol * fabs(z[c]));
            if (e > err) err = e;
        }
        err /= 8.0;
    }
    return err;
}

/* the end state: the free end state xf plus the end inputs z through Ge (friction inputs through
   Ur^T z where the low-rank form is on) and the mass columns */
static void end_state(const bs_model *m, const bs_state *s, int euler, const double *Ger, const double *Geu,
                      const double *xf, const double *z, double *xnew)
{
    int N2 = 2 * m->n_modes, nc = m->n_nodes, mc = m->inputs_per_node * nc, k = m->n_masses;
    memcpy(xnew, xf, N2 * sizeof(double));
    if (!euler && m->friction_rank > 0) {
        double w1[MAXR];
        for (int a = 0; a < m->friction_rank; a++) {
            double v = 0.0;
            for (int h2 = 0; h2 < nc; h2++) v += m->Ur[h2 * m->friction_rank + a] * z[h2];
            w1[a] = v;
        }
        gemv_t(Ger, w1, xnew, N2, m->friction_rank, 1);
        gemv_t(Geu + (size_t)nc * N2, z + nc, xnew, N2, mc - nc, 1);
    } else gemv_t(Geu, z, xnew, N2, mc, 1);
    for (int j = 0; j < k; j++) for (int i = 0; i < N2; i++) xnew[i] += s->mass_end_columns[j][i] * z[mc + j];
}

/* One step of level lev from s->t; om1 the speed at the step's end, acc dOmega/dt, ang1 the
 * rotation angle at the end, N0/N1 the load at the ends; euler: the inputs held at their end
 * value; modal: in the modal basis. Returns a step_status; xnew, unew out (STEP_ACCEPTED). */
static int try_step(const bs_model *m, bs_state *s, int lev, double om1, double acc, double ang1,
                    double N0, double N1, double *xnew, double *unew, double *err_out, int euler,
                    int modal)
{
    int n = m->n_modes, N2 = 2 * n, nc = m->n_nodes, mc = m->inputs_per_node * nc, k = m->n_masses;
    int mt = mc + k, ny = 4 * nc;
    double h = m->h_min * (double)(1LL << (m->n_levels - 1 - lev));
    const double *Phi = m->Phi + (size_t)lev * N2 * N2;
    const double *Gsu = m->GsBu + (size_t)lev * N2 * mc, *Geu = m->GeBu + (size_t)lev * N2 * mc;
    (void)n;
    const double *Ye = m->CyGeBu + (size_t)lev * ny * mc;
    const double *YeT = m->CyGeBu_cm + (size_t)lev * ny * mc;
    if (euler) { /* nodal inputs held at their end value: first order, L-stable */
        Geu = m->G0Bu + (size_t)lev * N2 * mc;
        Ye = m->CyG0Bu + (size_t)lev * ny * mc;
        YeT = m->CyG0Bu_cm + (size_t)lev * ny * mc;
    }
    if (modal) { /* the same step in the modal basis (xi in and out) */
        Gsu = m->GsBu_modal + (size_t)lev * N2 * mc;
        Geu = m->GeBu_modal + (size_t)lev * N2 * mc;
    }
    double xf[2 * MAXN], fe[MAXND], yf[4 * MAXNC];
    double z[MAXM];
    double aGe[MAXMASS][MAXM], aE[MAXMASS][MAXMASS], axf[MAXMASS], pBu[MAXMASS][MAXM], pf[MAXMASS];
    double pp[MAXMASS][MAXMASS];

    /* x_free: the end state with the unknown end inputs zero. Explicit modal forces: the load
       (N linear over the step), the rotation residual (held), the mass forces at the start */
    if (modal) block_phi(m->Phi_blocks + (size_t)lev * N2 * 2, s->xi, xf, N2);
    else gemv_t(Phi, s->x, xf, N2, N2, 0);
    const double *Gsr = (modal ? m->GsBu_Ur_modal : m->GsBu_Ur) + (size_t)lev * N2 * m->friction_rank;
    const double *Ger = (modal ? m->GeBu_Ur_modal : m->GeBu_Ur) + (size_t)lev * N2 * m->friction_rank;
    if (!euler && m->friction_rank > 0) { /* friction inputs through Ur^T u (Bu_f = Bu_f Ur Ur^T) */
        double w0[MAXR];
        for (int a = 0; a < m->friction_rank; a++) {
            double v = 0.0;
            for (int h2 = 0; h2 < nc; h2++) v += m->Ur[h2 * m->friction_rank + a] * s->u[h2];
            w0[a] = v;
        }
        gemv_t(Gsr, w0, xf, N2, m->friction_rank, 1);
        gemv_t(Gsu + (size_t)nc * N2, s->u + nc, xf, N2, mc - nc, 1);
    } else if (!euler) gemv_t(Gsu, s->u, xf, N2, mc, 1);
    const double *gl = (modal ? m->load_response_modal : m->load_response) + (size_t)lev * N2 * 2;
    for (int i = 0; i < N2; i++) xf[i] += N0 * gl[i] + N1 * gl[N2 + i];
    if (m->omega_ref != om1 || acc != 0.0) { /* physical steps only (bs_advance) */
        gemv_t(m->G0_disc + (size_t)lev * N2 * m->n_disc_modes, s->rotation_force, xf, N2, m->n_disc_modes, 1);
    }
    if (k > 0) { /* mass columns at the end of the step, their start forces into xf */
        double ang0 = ang1 - h * om1 + 0.5 * acc * h * h;
        for (int i = 0; i < m->n_disc_modes; i++) fe[i] = s->rotation_force[i] + N1 * m->phi_load[i];
        mass_columns(m, s, lev, modal, Geu, euler, ang0, ang1, om1, acc, fe, xf, aGe, pBu, aE, pp, axf, pf);
    }
    if (modal) outputs_m(m, xf, yf);
    else outputs(m, xf, yf);

    /* predictor: inputs extrapolated linearly */
    double ratio = s->has_prev && s->h_prev > 0 ? h / s->h_prev : 0.0;
    for (int c = 0; c < mt; c++) z[c] = s->u[c] + ratio * (s->u[c] - s->u_prev[c]);
    double zpred[MAXM];
    memcpy(zpred, z, mt * sizeof(double));

    step_ctx c = {m, s, mc, k, mt, ny, om1, Ye, YeT, yf, s->mass_output_columns, axf, pf, aGe, pBu, aE, pp, NULL};
    if (!solve_end_inputs(&c, lev, euler, modal, z, zpred)) {
        s->newton_fail++;
        return lev == m->n_levels - 1 ? STEP_NO_SOLUTION : STEP_NEWTON_FAILED;
    }
    double err = step_error(m, s, z, zpred, mt);
    *err_out = err;
    if (err > 1.0 && lev < m->accept_level) return STEP_ERROR_TOO_LARGE;
    end_state(m, s, euler, Ger, Geu, xf, z, xnew);
    memcpy(unew, z, mt * sizeof(double));
    return STEP_ACCEPTED;
}
