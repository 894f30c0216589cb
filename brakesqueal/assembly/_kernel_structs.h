/* _kernel_structs.h - part of _kernel.c (its sizes and the three structures the Python side
 * mirrors field by field: bs_model, newton_mat, bs_state); #included there, not compiled on its
 * own. The symbols are those of the module comment of _kernel.c. Matrices are stored per step
 * level (level 0: the largest step), column-major where the kernel multiplies them in axpy form
 * (the suffix _cm where a matrix is stored in both layouts). brakesqueal.assembly.kernel mirrors
 * the fields under the same names in the same order; bs_layout (_kernel_layout.c) reports their
 * offsets and sizes, which load_kernel compares with the mirror's. */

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

/* The model: sizes, propagators per step level, contact data (pointers into numpy arrays that the
 * owner keeps alive). N2 = 2 n_modes (the state), mc = inputs_per_node n_nodes (the nodal inputs),
 * ny = 4 n_nodes (the contact outputs y = Cy x). */
typedef struct {
    int n_modes;               /* modes n (state x = [q, q'] of N2 = 2 n) */
    int n_disc_modes;          /* disc modes nd (the first nd of the n modes) */
    int n_nodes;               /* contact nodes nc */
    int inputs_per_node;       /* nodal inputs a node: 1 mu P~; 2 and P - P~; 3 and T - T~ */
    int n_masses;              /* mistuning masses (_kernel_mass.c) */
    int n_levels;              /* step levels; level k has h = h_min 2^(n_levels - 1 - k) */
    int law_id;                /* friction law (brakesqueal.assembly.kernel.LAW_IDS) */
    int unilateral;            /* 1: nodes carry no tension (they leave the disc) */
    const double *Phi;         /* Phi (N2 x N2) */
    const double *GsBu;        /* Gs Bu (N2 x mc): the end state per unit start nodal input */
    const double *GeBu;        /* Ge Bu (N2 x mc): the end state per unit end nodal input */
    const double *Gs;          /* Gs (N2 x n): per unit start modal force (the masses' columns) */
    const double *Ge;          /* Ge (N2 x n): per unit end modal force */
    const double *CyGeBu;      /* Cy Ge Bu (ny x mc, row-major): the outputs per unit end input */
    const double *CyGe_disc;   /* Cy Ge (ny x nd, row-major) on the disc modes */
    const double *load_response; /* (N2 x 2): Gs phi_load, Ge phi_load (start and end load) */
    const double *G0Bu;        /* Gamma0 Bu (N2 x mc), Gamma0 = Gs + Ge: the inputs held at their end value */
    const double *CyG0Bu;      /* Cy Gamma0 Bu (ny x mc, row-major) */
    const double *CyGeBu_cm;   /* CyGeBu column-major (the products skip the inputs that are zero) */
    const double *CyG0Bu_cm;   /* CyG0Bu column-major */
    const double *Wn_cm;       /* Wn (nc x n) column-major: normal compressions delta = Wn q */
    const double *Vt_cm;       /* Vt (nc x n) column-major: tangential slips s = Vt q */
    const double *A_accel;     /* the acceleration rows of A (n x N2) */
    const double *Bu;          /* Bu (n x mc): the modal force per unit nodal input */
    const double *k_normal;    /* normal contact stiffness k_n per node [N/m] */
    const double *c_normal;    /* normal contact damping c_n per node [N s/m] */
    const double *k_tangential; /* tangential stiffness k_t per node [N/m] */
    const double *c_tangential; /* tangential damping c_t per node [N s/m] */
    const double *radii;       /* node radii r [m] (sliding speed Omega r) */
    const double *law_params;  /* friction law parameters (in the order of LAW_IDS) */
    const double *phi_load;    /* phi_load (n): modal force per unit load N */
    const double *mass;        /* masses m_j [kg] (n_masses) */
    const double *mass_amplitudes; /* W (n_masses x nd): the disc modes' amplitude at each mass */
    const double *mass_angle0; /* the masses' angles at zero rotation [rad] (n_masses) */
    const int *mode_diameters; /* nodal diameters of the disc modes (nd) */
    const int *mode_kind;      /* 0 axisymmetric, 1 cosine, 2 sine (nd) */
    const double *G_pair;      /* the pair matrix G (nd x nd, eq. 2.5) */
    const double *two_zeta_omega; /* 2 zeta omega of the disc modes (nd) */
    double omega_ref;          /* speed the propagators were built at [rad/s] */
    double h_min;              /* smallest step [s] */
    double min_ref_speed;      /* smallest reference speed V0 of the relative velocity [m/s] */
    double friction_scale;     /* factor on mu */
    double damping_onset;      /* compression over which the normal damper engages [m] */
    double rtol;               /* relative tolerance of the step's error estimate */
    double atol;               /* absolute tolerance of the step's error estimate [N] */
    double newton_tol;         /* Newton converged below this max |r| [N] */
    int max_newton;            /* Newton iterations at most */
    double chord_factor;       /* keep the Jacobian while the residual falls by this factor an iteration */
    int accept_level;          /* the error estimate refines down to this level; Newton failures below */
    /* low-rank contact solve: the friction inputs reach the modes only through Bu_f = -Vt^T =
       -Q S Ur^T of rank friction_rank (2 for the pin tip: its tangential translation and
       rocking), so while every node is in full contact the end-of-step equations reduce to
       w = Ur^T g(yf + Lr w) in w = Ur^T z_f (with masses: and the mass rows, in [w, um]) */
    int friction_rank;         /* r (0 < r <= MAXR; 0: the low-rank solve off) */
    const double *Ur;          /* Ur (nc x r, row-major, orthonormal) */
    const double *Lr;          /* Lr = (Cy Ge Bu_f) Ur (ny x r, row-major) */
    const double *GsBu_Ur;     /* Gs Bu_f Ur (N2 x r) */
    const double *GeBu_Ur;     /* Ge Bu_f Ur (N2 x r) */
    /* modal form (modal = 1; at the speed of the propagators): the state xi = T^-1 x in the real
       eigenbasis of A, where Phi is block diagonal (2 x 2 a pair of eigenvalues) */
    int modal;                 /* 1: the modal form is set */
    const double *Phi_blocks;  /* the 2 x 2 blocks of Phi in that basis (4 numbers a block) */
    const double *GsBu_modal;  /* T^-1 Gs Bu */
    const double *GeBu_modal;  /* T^-1 Ge Bu */
    const double *GsBu_Ur_modal; /* T^-1 Gs Bu_f Ur */
    const double *GeBu_Ur_modal; /* T^-1 Ge Bu_f Ur */
    const double *load_response_modal; /* T^-1 load_response */
    const double *C_modal;     /* the factored output rows [Rn q, Rn q', Rv q', (Rv q)] times T */
    const double *T;           /* T (N2 x N2): x = T xi */
    const double *T_inv;       /* T^-1 (N2 x N2) */
    int lin_start;             /* 1: the reduced Newton starts from the last solution's linearisation */
    /* factored outputs of the modal form: Wn = Un Rn, Vt = Uv Rv (the singular values dropped
       are below rounding) */
    int rank_normal;           /* rn: columns of Un */
    int rank_tangential;       /* rv: columns of Uv */
    const double *Un;          /* Un (nc x rn, row-major, orthonormal) */
    const double *Uv;          /* Uv (nc x rv, row-major, orthonormal) */
    double mass_dtheta;        /* largest rotation from the reference angle of the masses' Taylor
                                  expansions [rad] (0: evaluated directly every step) */
    double *mass_cache;        /* owner's work array of the expansions (bs_mass_cache_len doubles) */
    const double *Ge_disc_modal; /* T^-1 Ge on the disc modes (nd x N2, row-major) */
    const double *Gs_disc_modal; /* T^-1 Gs on the disc modes (nd x N2, row-major) */
    const double *A_accel_modal; /* (A_accel T) rows of the disc modes (nd x N2, row-major) */
    const double *T_disc_q;    /* the rows of T of the disc modes' q (nd x N2, row-major) */
    const double *T_disc_v;    /* the rows of T of the disc modes' q' (nd x N2, row-major) */
    const double *G0_disc;     /* Gamma0 on the disc modes (N2 x nd): the held rotation residual */
    const double *gap;         /* per node or NULL: compression at which the normal spring is
                                  unloaded, P~ = k_n (delta - gap) + c_n w delta' (disc_brake.DiscBrake) */
} bs_model;

/* The factorised Newton matrix. Rows that are identities (an input that is identically zero
 * over the iteration: the normal correction of a node in full contact, the tangential one of a
 * node in contact) are solved directly; only the others are factorised (13 of 26 unknowns
 * while every node is in contact). Kept in the state from step to step: the next step at the
 * same level starts its chord iterations with it (refreshed when they stall), so that smooth
 * stretches factorise rarely; `level` < 0 or `valid` = 0: not reusable. */
typedef struct {
    int n_unknowns;            /* mt: nodal inputs and mass forces */
    int n_active;              /* rows factorised */
    int n_trivial;             /* unit rows, solved directly */
    int level;                 /* the step level it was built at (-1: never reused) */
    int valid;                 /* 1: factorised */
    int active[MAXM];          /* the factorised rows */
    int trivial[MAXM];         /* the unit rows */
    int pivots[MAXM];          /* row pivots of the LU */
    int unit_row[MAXM];        /* 1: row i of the Jacobian is the unit row e_i */
    double jacobian[MAXM * MAXM]; /* the full Jacobian (row-major, mt x mt) */
    double lu_active[MAXM * MAXM]; /* the LU of the active block (n_active x n_active) */
} newton_mat;

/* The state: time, x, inputs, step control, work space. */
typedef struct {
    double t;                  /* time [s] */
    double x[2 * MAXN];        /* x = [q, q'] */
    double u[MAXM];            /* nodal inputs at t (mc) then mass forces (n_masses) */
    double u_prev[MAXM];       /* inputs one step back, for the predictor */
    double h_prev;             /* the last step [s] */
    double rotation_force[MAXND]; /* rotation residual force at t (disc modes) */
    int level;                 /* the current step level */
    int calm;                  /* calm steps in a row (the step grows after two) */
    int64_t steps;             /* accepted steps */
    int64_t rejected;          /* rejected steps */
    int64_t newton_iters;      /* Newton iterations */
    int64_t newton_fail;       /* Newton failures */
    int64_t held_input_steps;  /* steps with the inputs held at their end value */
    int has_prev;              /* 1: u_prev and h_prev hold a step */
    /* work space of the mass columns (kept here so that instances share no memory) */
    double mass_end_columns[MAXMASS][2 * MAXN];  /* E = Ge psi of each mass (_kernel_mass.c) */
    double mass_output_columns[MAXMASS][4 * MAXNC]; /* Ym = Cy Ge psi */
    double mass_accel_rows[MAXMASS][2 * MAXN];   /* aA = A_accel^T psi */
    newton_mat newton_matrix;  /* the last factorised Newton matrix */
    double xi[2 * MAXN];       /* xi = T^-1 x, the state in the modal basis (bs_model.modal) */
    int xi_ok;                 /* 1: xi holds the state (whoever changes x or the basis sets 0) */
    int x_stale;               /* 1: x is behind xi (x is current after every bs_advance) */
    /* the last reduced solve's law evaluation (newton_lr, _kernel_contact.c); lin_ok = 0: none
       (the next start extrapolates) */
    double lin_outputs[4 * MAXNC]; /* y* = [delta, delta', s'] (3 x nc) */
    double lin_inputs[MAXNC];  /* friction inputs g* */
    double lin_tangent[12 * MAXNC]; /* q* = [dg/ddelta, dg/ddelta', dg/ds'] (3 x nc) */
    double lin_unknowns[MAXR + MAXMASS]; /* v* = [w, um] */
    int lin_ok;                /* 1: lin_* hold an evaluation */
    double mass_ref_angle[MAXLEV * MAXMASS]; /* reference angles of the masses' expansions, per
                                                level and mass (_kernel_mass.c) */
    int mass_ref_ok[MAXLEV * MAXMASS]; /* 1: mass_ref_angle is set */
} bs_state;
