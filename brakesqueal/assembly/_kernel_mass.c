/* The mistuning masses' columns of the end-of-step equations (#included by _kernel.c).
 *
 * Mass j at the rotation angle th has the point shapes psi(th) (nd), psi_i = W_i cw_i(n_i th)
 * (cw = cos, sin or 1 by the mode's kind). A step needs linear images M psi of them:
 *   E = Ge psi (end of step), S = Gs psi (start), Ym = CyGe_disc psi, aA = A_accel^T psi, pBu = Bu^T psi,
 *   gA = GeBu^T aA, gQ1 = GeBu_q^T psi', gQ2 = GeBu_q^T psi'', gV1 = GeBu_v^T psi'
 * (GeBu_q, GeBu_v: the rows of GeBu of the disc modes' q and q'), from which, with om, acc at the end,
 *   a_j . x = aA . x + (om^2 psi'' + acc psi') . q + 2 om psi' . q'           (mass row, eq. C.5-C.7)
 *   a_j^T GeBu = gA + om^2 gQ2 + acc gQ1 + 2 om gV1.
 * Each f = M psi^(p) is evaluated by its Taylor expansion about a reference angle th_r, kept per
 * step level and mass:
 *   f(th_r + d) = f_0 + d f_1 + d^2/2 f_2 + R,   f_r = M psi^(p+r)(th_r)  (exact derivatives:
 *   psi^(r)_i = W_i n_i^r cw_i^(r), cw^(r)(x) = cos / sin (x + r pi/2)),
 *   |R| <= |d|^3 / 6 max |M psi^(p+3)| <= (n_max |d|)^3 / 6 * n_max^p |M| |W|,
 * so |d| <= mass_dtheta = (6 tol)^(1/3) / n_max (set by the Python side from
 * StepperOptions.mass_taylor_tol) keeps the remainder below tol relative to the scale
 * n_max^p |M| |W| of f. The reference angle is state (bs_state.mass_ref_angle: the decision to move it
 * depends on the state only); the expansion coefficients are a function of it and of the model,
 * kept in the owner's work array bs_model.mass_cache and recomputed when their tags (reference
 * angle, form) do not match, so a restored state reproduces the uninterrupted run bit for bit.
 *
 * Modal form (xi = T^-1 x; only at om = omega_ref, acc = 0): E, S -> T_inv Ge psi, T_inv Gs psi;
 * aA -> T^T a with the rotation terms folded in: (A_accel T)^T psi + om^2 T_disc_q^T psi'' + 2 om T_disc_v^T psi'
 * (T_disc_q, T_disc_v: the rows of T of q and q' of the disc modes); gA -> GeBu_modal^T (T^T a) = a^T GeBu; gQ1,
 * gQ2, gV1 unused. Where a step moves the mass too far for the expansions to pay (and for the
 * held-input steps) the columns are evaluated directly at the step's angles, the rotation terms
 * at its speed folded in the same way.
 */

#define MORD 3     /* Taylor coefficients kept: f, f', f'' */

/* length of the quantities of one slot: E, S, aA (N2 each), Ym (ny), gA, pBu, gQ1, gQ2, gV1 (mc) */
static int mass_len(const bs_model *m)
{
    return 3 * 2 * m->n_modes + 4 * m->n_nodes + 5 * m->inputs_per_node * m->n_nodes;
}

/* doubles of one slot: tags [valid, form, reference angle, 0], then MORD x mass_len */
static int mass_stride(const bs_model *m)
{
    return 4 + MORD * mass_len(m);
}

/* doubles the owner allocates for bs_model.mass_cache: a slot per level and mass and one scratch */
int64_t bs_mass_cache_len(const bs_model *m)
{
    return ((int64_t)m->n_levels * m->n_masses + 1) * mass_stride(m);
}

/* psi^(r)(th) of mass j for r < nord at rotation angle ang (th = angle0_j + ang) */
static void mass_derivs(const bs_model *m, int j, double ang, int nord, double (*d)[MAXND])
{
    const double *W = m->mass_amplitudes + (size_t)j * m->n_disc_modes;
    double th = m->mass_angle0[j] + ang, c1 = cos(th), s1 = sin(th);
    int nmax = 0;
    for (int i = 0; i < m->n_disc_modes; i++) if (m->mode_diameters[i] > nmax) nmax = m->mode_diameters[i];
    double cn[nmax + 1], sn[nmax + 1];
    cn[0] = 1.0; sn[0] = 0.0;
    for (int k = 1; k <= nmax; k++) {
        cn[k] = cn[k - 1] * c1 - sn[k - 1] * s1;
        sn[k] = sn[k - 1] * c1 + cn[k - 1] * s1;
    }
    for (int i = 0; i < m->n_disc_modes; i++) {
        int nn = m->mode_diameters[i], kind = m->mode_kind[i];
        double c = cn[nn], s = sn[nn], f = W[i];
        for (int r = 0; r < nord; r++, f *= nn) {
            /* cos(x + r pi/2) = c, -s, -c, s;  sin(x + r pi/2) = s, c, -s, -c */
            double v = kind == 0 ? (r == 0 ? 1.0 : 0.0)
                     : kind == 1 ? (r % 4 == 0 ? c : r % 4 == 1 ? -s : r % 4 == 2 ? -c : s)
                     : (r % 4 == 0 ? s : r % 4 == 1 ? c : r % 4 == 2 ? -s : -c);
            d[r][i] = f * v;
        }
    }
}

/* out (rows) = sum_l p[l] col_l, the columns of length `rows` `ld` apart (axpy form) */
static void combine(const double *cols, size_t ld, const double *p, int nd, double *out, int rows)
{
    memset(out, 0, (size_t)rows * sizeof(double));
    for (int l = 0; l < nd; l++) {
        double pl = p[l];
        if (pl == 0.0) continue;
        const double *a = cols + (size_t)l * ld;
        for (int i = 0; i < rows; i++) out[i] += pl * a[i];
    }
}

/* the coefficients f_r (r < nord) of slot q: S from psi at angle angS, the rest at ang;
   form 1: modal; Geu: the end-input columns the mass rows see (N2 x mc, column-major).
   fold: the rotation terms of a_j at (om, acc) folded into aA (and so into gA; gQ1, gQ2, gV1
   zero): the modal form (at omega_ref) and the direct evaluation at the step's speed */
static void mass_refresh(const bs_model *m, double *q, int lev, int j, double angS, double ang,
                         int nord, int form, const double *Geu, int fold, double om, double acc)
{
    int n = m->n_modes, N2 = 2 * n, nd = m->n_disc_modes, ny = 4 * m->n_nodes;
    int mc = m->inputs_per_node * m->n_nodes, L = mass_len(m);
    double d[MORD + 2][MAXND], dS[MORD][MAXND];
    mass_derivs(m, j, ang, nord + 2, d);
    mass_derivs(m, j, angS, nord, dS);
    const double *Ge = form ? m->Ge_disc_modal + (size_t)lev * nd * N2 : m->Ge + (size_t)lev * N2 * n;
    const double *Gs = form ? m->Gs_disc_modal + (size_t)lev * nd * N2 : m->Gs + (size_t)lev * N2 * n;
    const double *Yef = m->CyGe_disc + (size_t)lev * ny * nd;
    for (int r = 0; r < nord; r++) {
        double *E = q + 4 + (size_t)r * L, *S = E + N2, *aA = S + N2, *Ym = aA + N2;
        double *gA = Ym + ny, *pBu = gA + mc, *gQ1 = pBu + mc, *gQ2 = gQ1 + mc, *gV1 = gQ2 + mc;
        combine(Ge, N2, d[r], nd, E, N2);
        combine(Gs, N2, dS[r], nd, S, N2);
        combine(form ? m->A_accel_modal : m->A_accel, N2, d[r], nd, aA, N2);
        if (fold) { /* + [om^2 psi'' + acc psi'; 2 om psi'] on the disc modes' q and q' (T^T of it) */
            double bq[MAXND], bv[MAXND], t[2 * MAXN];
            for (int l = 0; l < nd; l++) {
                bq[l] = om * om * d[r + 2][l] + acc * d[r + 1][l];
                bv[l] = 2.0 * om * d[r + 1][l];
            }
            if (form) {
                combine(m->T_disc_q, N2, bq, nd, t, N2);
                for (int i = 0; i < N2; i++) aA[i] += t[i];
                combine(m->T_disc_v, N2, bv, nd, t, N2);
                for (int i = 0; i < N2; i++) aA[i] += t[i];
            } else for (int l = 0; l < nd; l++) { aA[l] += bq[l]; aA[n + l] += bv[l]; }
        }
        matvec(Yef, d[r], Ym, ny, nd, 0);
        combine(m->Bu, mc, d[r], nd, pBu, mc);
        for (int c = 0; c < mc; c++) {
            const double *g = Geu + (size_t)c * N2;
            gA[c] = dot(aA, g, N2);
            gQ1[c] = fold ? 0.0 : dot(g, d[r + 1], nd);
            gQ2[c] = fold ? 0.0 : dot(g, d[r + 2], nd);
            gV1[c] = fold ? 0.0 : dot(g + n, d[r + 1], nd);
        }
    }
    q[0] = 1.0; q[1] = form; q[2] = ang; q[3] = 0.0;
}

/* out = f(d) = f_0 + d (f_1 + d / 2 f_2) from the coefficients `L` apart (nord 1: f_0) */
static void taylor(const double *f0, int L, int nord, double d, double *out, int rows)
{
    if (nord == 1) { memcpy(out, f0, (size_t)rows * sizeof(double)); return; }
    const double *f1 = f0 + L, *f2 = f1 + L;
    double h = 0.5 * d;
    for (int i = 0; i < rows; i++) out[i] = f0[i] + d * (f1[i] + h * f2[i]);
}

/* the slot of mass j for a step from ang0 to ang1 (the coefficients valid there), its
   expansion offsets *d0 (start), *d1 (end) and its number of coefficients */
static const double *mass_slot(const bs_model *m, bs_state *s, int lev, int j, double ang0, double ang1,
                               int form, const double *Geu, int direct, double om, double acc,
                               double *d0, double *d1, int *nord)
{
    double dth = m->mass_dtheta;
    double *scratch = m->mass_cache + (size_t)m->n_levels * m->n_masses * mass_stride(m);
    /* cached while a step moves the mass by at most dth / 2 (so that a slot's range, 1.8 dth,
       lasts at least ~4 steps: a refresh costs MORD direct evaluations) */
    if (direct || !(dth > 0.0) || fabs(ang1 - ang0) > 0.5 * dth || lev >= MAXLEV) {
        mass_refresh(m, scratch, lev, j, ang0, ang1, 1, form, Geu, 1, form ? m->omega_ref : om, form ? 0.0 : acc);
        scratch[0] = 0.0;
        *d0 = *d1 = 0.0; *nord = 1;
        return scratch;
    }
    int id = lev * MAXMASS + j;
    double ref = s->mass_ref_angle[id];
    if (!s->mass_ref_ok[id] || fabs(ang0 - ref) > dth || fabs(ang1 - ref) > dth) {
        ref = ang0 + copysign(0.9 * dth, ang1 - ang0); /* the range ahead of the mass */
        s->mass_ref_angle[id] = ref;
        s->mass_ref_ok[id] = 1;
    }
    double *q = m->mass_cache + (size_t)(lev * m->n_masses + j) * mass_stride(m);
    if (!(q[0] == 1.0 && q[1] == (double)form && q[2] == ref))
        mass_refresh(m, q, lev, j, ref, ref, MORD, form, Geu, form, m->omega_ref, 0.0);
    *d0 = ang0 - ref; *d1 = ang1 - ref; *nord = MORD;
    return q;
}

/* The mass columns of a step (step_ctx): E_j, Ym_j (into the state's work space), axf, aGe, pBu,
 * aE, pp, pf; adds the start forces S_j um_j to xf (xf: the free end state in the basis of
 * `form`, without them). fe: the explicit end force on the disc modes (pf_j = psi_j . fe). */
static void mass_columns(const bs_model *m, bs_state *s, int lev, int form, const double *Geu, int direct,
                         double ang0, double ang1, double om, double acc, const double *fe, double *xf,
                         double (*aGe)[MAXM], double (*pBu)[MAXM], double (*aE)[MAXMASS],
                         double (*pp)[MAXMASS], double *axf, double *pf)
{
    int n = m->n_modes, N2 = 2 * n, nd = m->n_disc_modes, ny = 4 * m->n_nodes;
    int mc = m->inputs_per_node * m->n_nodes, k = m->n_masses, L = mass_len(m);
    double (*aA)[2 * MAXN] = s->mass_accel_rows, psi[k][3][MAXND], t[2 * MAXN];
    int fold[k];
    for (int j = 0; j < k; j++) {
        double d0, d1;
        int nord;
        const double *q = mass_slot(m, s, lev, j, ang0, ang1, form, Geu, direct, om, acc, &d0, &d1, &nord) + 4;
        fold[j] = form || nord == 1;
        taylor(q, L, nord, d1, s->mass_end_columns[j], N2);
        taylor(q + N2, L, nord, d0, t, N2);
        for (int i = 0; i < N2; i++) xf[i] += t[i] * s->u[mc + j];
        taylor(q + 2 * N2, L, nord, d1, aA[j], N2);
        taylor(q + 3 * N2, L, nord, d1, s->mass_output_columns[j], ny);
        double g[5 * MAXM];
        taylor(q + 3 * N2 + ny, L, nord, d1, g, 5 * mc);
        for (int c = 0; c < mc; c++) {
            aGe[j][c] = g[c] + (fold[j] ? 0.0 : om * om * g[3 * mc + c] + acc * g[2 * mc + c] + 2.0 * om * g[4 * mc + c]);
            pBu[j][c] = g[mc + c];
        }
        mass_derivs(m, j, ang1, fold[j] ? 1 : 3, psi[j]);  /* psi', psi'' only for the rotation terms */
        if (!fold[j]) /* the rotation terms of a_j: b_q = om^2 psi'' + acc psi', b_v = 2 om psi' */
            for (int l = 0; l < nd; l++) {
                psi[j][2][l] = om * om * psi[j][2][l] + acc * psi[j][1][l];
                psi[j][1][l] *= 2.0 * om;
            }
    }
    for (int j = 0; j < k; j++) {
        axf[j] = dot(aA[j], xf, N2) + (fold[j] ? 0.0 : dot(psi[j][2], xf, nd) + dot(psi[j][1], xf + n, nd));
        for (int i2 = 0; i2 < k; i2++) {
            aE[j][i2] = dot(aA[j], s->mass_end_columns[i2], N2)
                      + (fold[j] ? 0.0 : dot(psi[j][2], s->mass_end_columns[i2], nd)
                                       + dot(psi[j][1], s->mass_end_columns[i2] + n, nd));
            pp[j][i2] = dot(psi[j][0], psi[i2][0], nd);
        }
        pf[j] = dot(psi[j][0], fe, nd);
    }
}
