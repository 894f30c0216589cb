/* fmi2_wrapper_python.c - part of fmi2_wrapper.c (the Python runtime of a host without Python (loaded, initialized and finalized by this library)); compiled as part of it (#include there), not
 * on its own: it uses the types, the record and the helpers declared before its #include. */

/* ---- the Python runtime of a host without Python --------------------------------------- */
static void *main_thread = NULL;
static int embedded = 0; /* this library started the interpreter */
static void (*restore_thread)(void *) = NULL;
static int (*finalize)(void) = NULL;

/* At exit of a host without Python: finalize the interpreter this library started, on the
   exit handlers' turn (before the shared libraries' finalizers run, which otherwise find
   the heap of the still-running interpreter's extensions, e.g. scipy's libgfortran). */
static void finalize_python(void)
{
    restore_thread(main_thread);
    finalize();
}

/* In the interpreter this library started: sys.argv, and the site-packages (``env_sites``,
   ':'-separated, else the recorded ones) appended to sys.path, handed over as hex (no quoting
   problems); their .pth files are not run. */
static void append_site_packages(int (*run)(const char *), const char *env_sites)
{
    char *code, *w;
    size_t i, n = 256 + (env_sites ? 2 * strlen(env_sites) : 0);
    for (i = 0; i < record.n_site_packages; i++)
        n += 2 * strlen(record.site_packages[i]) + 8;
    code = malloc(n);
    if (!code)
        return;
    w = code + sprintf(code, "import sys\nif not getattr(sys, 'argv', None): sys.argv = ['']\n"
                             "for p in '");
    if (env_sites && *env_sites)
        for (const char *p = env_sites; *p; p++)
            w += *p == ':' ? sprintf(w, " ") : sprintf(w, "%02x", (unsigned char)*p);
    else
        for (i = 0; i < record.n_site_packages; i++) {
            for (const char *p = record.site_packages[i]; *p; p++)
                w += sprintf(w, "%02x", (unsigned char)*p);
            w += sprintf(w, " ");
        }
    sprintf(w, "'.split():\n    p = bytes.fromhex(p).decode()\n    p in sys.path or sys.path.append(p)\n");
    run(code);
    free(code);
}

static int python_ready(void)
{
    int (*is_initialized)(void);
    void (*initialize)(int);
    int (*run)(const char *);
    void *(*save_thread)(void);
    void (*set_home)(const wchar_t *);
    static wchar_t home[PATH_MAX];
    void *sym = dlsym(RTLD_DEFAULT, "Py_IsInitialized"), *lib = RTLD_DEFAULT;
    const char *path = getenv("BRAKESQUEAL_FMU_LIBPYTHON"), *env_home = getenv("BRAKESQUEAL_FMU_PYTHONHOME");
    const char *env_sites = getenv("BRAKESQUEAL_FMU_SITE_PACKAGES");

    if (sym) {
        memcpy(&is_initialized, &sym, sizeof sym);
        if (is_initialized())
            return 1; /* a Python host (fmpy, ...): nothing to do */
    }
    if (!path || !*path)
        path = record.libpython;
    if (!sym) {
        if (!path || !*path) {
            snprintf(inner_error, sizeof inner_error, "FMI wrapper: no Python in this process and no libpython "
                     "recorded in the FMU: set BRAKESQUEAL_FMU_LIBPYTHON to a libpython3.x.so");
            return 0;
        }
        lib = dlopen(path, RTLD_NOW | RTLD_GLOBAL | RTLD_NODELETE);
        if (!lib) {
            const char *why = dlerror();
            snprintf(inner_error, sizeof inner_error, "FMI wrapper: cannot load the Python runtime %s: %s "
                     "(set BRAKESQUEAL_FMU_LIBPYTHON)", path, why ? why : "?");
            return 0;
        }
    }
#define RESOLVE(var, name)                                                                 \
    {                                                                                       \
        void *s = dlsym(lib, name);                                                         \
        memcpy(&var, &s, sizeof s);                                                         \
    }
    RESOLVE(is_initialized, "Py_IsInitialized")
    RESOLVE(initialize, "Py_InitializeEx")
    RESOLVE(run, "PyRun_SimpleString")
    RESOLVE(save_thread, "PyEval_SaveThread")
    RESOLVE(set_home, "Py_SetPythonHome")
    if (!is_initialized || !initialize || !run || !save_thread) {
        snprintf(inner_error, sizeof inner_error, "FMI wrapper: %s is not a Python 3 runtime", path ? path : "?");
        return 0;
    }
    if (is_initialized())
        return 1;
    if (!env_home || !*env_home)
        env_home = record.python_home;
    if (set_home && env_home && *env_home && mbstowcs(home, env_home, PATH_MAX) < PATH_MAX)
        set_home(home);
    initialize(0); /* no signal handlers: the host keeps its own */
    append_site_packages(run, env_sites);
    main_thread = save_thread(); /* release the GIL: pythonfmu takes it per call (PyGILState_Ensure) */
    embedded = 1;
    RESOLVE(restore_thread, "PyEval_RestoreThread")
    RESOLVE(finalize, "Py_FinalizeEx")
    if (restore_thread && finalize)
        atexit(finalize_python); /* before the libraries' own finalizers (scipy's libgfortran) */
    return 1;
}

/* pythonfmu 0.7.0 keeps its interpreter state in a namespace-scope std::shared_ptr (pyState,
   PySlaveInstance.cpp) and resets it in a library destructor (finalizePythonInterpreter).
   The binary cannot be unloaded (it defines STB_GNU_UNIQUE symbols: dlclose leaves it), so at
   exit the C++ exit handlers destroy pyState first and the loader's finalizer then assigns to
   the destroyed pointer: it decrements the freed control block (a use after free valgrind
   shows), which corrupted the heap in some runs ("corrupted double-linked list", segfaults at
   exit). Releasing the state here, from an exit handler registered after pythonfmu's (so it
   runs before them) or before this library unloads it, leaves both of pythonfmu's paths an
   empty pointer. Nothing refers to the state but that pointer (instances do not hold it). */
static void (*inner_release_state)(void) = NULL;
static void release_python_state(void)
{
    void (*release)(void) = inner_release_state;
    inner_release_state = NULL;
    if (release)
        release();
}

static void load_inner(void)
{
    static const char anchor = 0; /* any object of this library, for dladdr */
    Dl_info info;
    char self[PATH_MAX], path[PATH_MAX + 64];
    size_t n;
    char *slash;

    if (!dladdr(&anchor, &info) || !info.dli_fname) {
        snprintf(inner_error, sizeof inner_error, "FMI wrapper: dladdr cannot locate the wrapper library");
        return;
    }
    if (!realpath(info.dli_fname, self))
        copy_path(self, sizeof self, info.dli_fname);
    n = strlen(self);
    if (n + sizeof RECORD_PATH + sizeof INNER_SUFFIX >= sizeof path) {
        snprintf(inner_error, sizeof inner_error, "FMI wrapper: path too long: %s", self);
        return;
    }
    slash = strrchr(self, '/');
    if (slash) {
        memcpy(path, self, (size_t)(slash - self));
        strcpy(path + (slash - self), RECORD_PATH);
        parse_record(path);
    }
    if (!python_ready())
        return;
    /* in a host without Python, stay loaded: the interpreter started here is finalized at
       exit by finalize_python (a Python host finalizes its own interpreter first and then
       unloads us; pythonfmu's finalizers must not run after that, so no pinning there) */
    if (embedded)
        dlopen(self, RTLD_NOW | RTLD_NOLOAD | RTLD_NODELETE);
    if (n > 3 && strcmp(self + n - 3, ".so") == 0)
        n -= 3;
    memcpy(path, self, n);
    memcpy(path + n, INNER_SUFFIX, sizeof INNER_SUFFIX);

    /* RTLD_LOCAL: the inner fmi2* symbols must not interpose on those of any other FMU */
    inner_handle = dlopen(path, RTLD_LAZY | RTLD_LOCAL);
    if (!inner_handle) {
        const char *why = dlerror();
        snprintf(inner_error, sizeof inner_error, "FMI wrapper: cannot load %s: %s", path, why ? why : "?");
        return;
    }
#define LOAD_POINTER(name)                                                                 \
    {                                                                                       \
        void *symbol = dlsym(inner_handle, #name);                                          \
        memcpy(&inner.name, &symbol, sizeof symbol);                                        \
    }
    INNER_FUNCTIONS(LOAD_POINTER)
    if (!inner.fmi2Instantiate || !inner.fmi2FreeInstance) {
        snprintf(inner_error, sizeof inner_error, "FMI wrapper: %s lacks fmi2Instantiate / fmi2FreeInstance", path);
        dlclose(inner_handle);
        inner_handle = NULL;
        memset(&inner, 0, sizeof inner);
        return;
    }
    {
        void *symbol = dlsym(inner_handle, "finalizePythonInterpreter");
        memcpy(&inner_release_state, &symbol, sizeof symbol);
        if (inner_release_state)
            atexit(release_python_state); /* registered after pythonfmu's ~pyState: runs first */
    }
}

static int inner_loaded(void)
{
    pthread_once(&inner_once, load_inner);
    return inner_handle != NULL;
}

/* Unloading this library unloads the pythonfmu binary too when no instance of it is alive
   (fmpy unloads after every instance). With live instances (a host that exits without
   freeing them) it stays: a dlclose from here inside the loader's exit finalization, after a
   Python host finalized its interpreter, released pythonfmu's objects a second time. */
static int live_instances = 0;
__attribute__((destructor)) static void unload_inner(void)
{
    if (inner_handle && __atomic_load_n(&live_instances, __ATOMIC_SEQ_CST) == 0) {
        release_python_state();
        dlclose(inner_handle);
        inner_handle = NULL;
    }
    free(record.vars);
    free(record.text);
}
