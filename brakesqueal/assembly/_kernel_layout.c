/* _kernel_layout.c - part of _kernel.c (the layout of the structures the Python side mirrors);
 * #included at its end, not compiled on its own.
 *
 * bs_layout reports offsetof() and sizeof() of every field of bs_model, newton_mat and bs_state
 * (_kernel_structs.h), in declaration order, so that brakesqueal.assembly.kernel checks its ctypes
 * mirror field by field (load_kernel; tests/test_kernel_layout.py for every size class). A field
 * added to a structure goes into its table here too (the test compares the tables with the
 * declarations). */
#include <stddef.h>

typedef struct { const char *name; size_t offset, size; } bs_field;

#define FIELD(T, f) {#f, offsetof(T, f), sizeof(((T *)0)->f)}
#define F_M(f) FIELD(bs_model, f)
#define F_N(f) FIELD(newton_mat, f)
#define F_S(f) FIELD(bs_state, f)

static const bs_field bs_model_fields[] = {
    F_M(n_modes), F_M(n_disc_modes), F_M(n_nodes), F_M(inputs_per_node), F_M(n_masses), F_M(n_levels),
    F_M(law_id), F_M(unilateral), F_M(Phi), F_M(GsBu), F_M(GeBu), F_M(Gs), F_M(Ge), F_M(CyGeBu),
    F_M(CyGe_disc), F_M(load_response), F_M(G0Bu), F_M(CyG0Bu), F_M(CyGeBu_cm), F_M(CyG0Bu_cm), F_M(Wn_cm),
    F_M(Vt_cm), F_M(A_accel), F_M(Bu), F_M(k_normal), F_M(c_normal), F_M(k_tangential), F_M(c_tangential),
    F_M(radii), F_M(law_params), F_M(phi_load), F_M(mass), F_M(mass_amplitudes), F_M(mass_angle0),
    F_M(mode_diameters), F_M(mode_kind), F_M(G_pair), F_M(two_zeta_omega), F_M(omega_ref), F_M(h_min),
    F_M(min_ref_speed), F_M(friction_scale), F_M(damping_onset), F_M(rtol), F_M(atol), F_M(newton_tol),
    F_M(max_newton), F_M(chord_factor), F_M(accept_level), F_M(friction_rank), F_M(Ur), F_M(Lr),
    F_M(GsBu_Ur), F_M(GeBu_Ur), F_M(modal), F_M(Phi_blocks), F_M(GsBu_modal), F_M(GeBu_modal),
    F_M(GsBu_Ur_modal), F_M(GeBu_Ur_modal), F_M(load_response_modal), F_M(C_modal), F_M(T), F_M(T_inv),
    F_M(lin_start), F_M(rank_normal), F_M(rank_tangential), F_M(Un), F_M(Uv), F_M(mass_dtheta),
    F_M(mass_cache), F_M(Ge_disc_modal), F_M(Gs_disc_modal), F_M(A_accel_modal), F_M(T_disc_q),
    F_M(T_disc_v), F_M(G0_disc), F_M(gap),
};
static const bs_field newton_mat_fields[] = {
    F_N(n_unknowns), F_N(n_active), F_N(n_trivial), F_N(level), F_N(valid), F_N(active), F_N(trivial),
    F_N(pivots), F_N(unit_row), F_N(jacobian), F_N(lu_active),
};
static const bs_field bs_state_fields[] = {
    F_S(t), F_S(x), F_S(u), F_S(u_prev), F_S(h_prev), F_S(rotation_force), F_S(level), F_S(calm),
    F_S(steps), F_S(rejected), F_S(newton_iters), F_S(newton_fail), F_S(held_input_steps), F_S(has_prev),
    F_S(mass_end_columns), F_S(mass_output_columns), F_S(mass_accel_rows), F_S(newton_matrix), F_S(xi),
    F_S(xi_ok), F_S(x_stale), F_S(lin_outputs), F_S(lin_inputs), F_S(lin_tangent), F_S(lin_unknowns),
    F_S(lin_ok), F_S(mass_ref_angle), F_S(mass_ref_ok),
};

/* The layout of `structure` ("bs_model", "newton_mat" or "bs_state"): index < 0 gives the number
 * of its fields and *size = its sizeof; 0 <= index < fields gives the index-th field's name, offset
 * and size (returns the number of fields). Returns -1 for another name or an index beyond the
 * fields. */
int bs_layout(const char *structure, int index, const char **name, int64_t *offset, int64_t *size)
{
    static const struct { const char *name; const bs_field *fields; int count; size_t size; } tables[] = {
        {"bs_model", bs_model_fields, (int)(sizeof bs_model_fields / sizeof(bs_field)), sizeof(bs_model)},
        {"newton_mat", newton_mat_fields, (int)(sizeof newton_mat_fields / sizeof(bs_field)), sizeof(newton_mat)},
        {"bs_state", bs_state_fields, (int)(sizeof bs_state_fields / sizeof(bs_field)), sizeof(bs_state)},
    };
    for (size_t k = 0; k < sizeof tables / sizeof tables[0]; k++) {
        if (strcmp(structure, tables[k].name) != 0) continue;
        if (index < 0) { *size = (int64_t)tables[k].size; return tables[k].count; }
        if (index >= tables[k].count) return -1;
        const bs_field *f = tables[k].fields + index;
        *name = f->name; *offset = (int64_t)f->offset; *size = (int64_t)f->size;
        return tables[k].count;
    }
    return -1;
}
