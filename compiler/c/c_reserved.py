"""Identifiers the generated C cannot use for its own names: keywords and the standard headers.

The generated ``<prefix>.h`` / ``<prefix>.c`` / driver include ``<stdbool.h>``, ``<stddef.h>``,
``<stdint.h>``, ``<math.h>``, ``<string.h>``, ``<inttypes.h>``, ``<stdio.h>``, ``<stdlib.h>`` and
the support files ``pnl_prng.h`` and ``pnl_rt.h``.  Every name the generated code declares is either
``<prefix>_...`` / ``<PREFIX>_...`` or a member of the hooks struct.  So:

* a prefix is *reserved* (:func:`prefix_reserved`) when it is a keyword, starts with an
  underscore, or when some identifier of those headers (or of the support files) is the prefix
  itself or starts with ``<prefix>_`` or ``<PREFIX>_`` (``uint32`` -> ``uint32_t``, ``size`` ->
  ``size_t``, ``int`` -> ``INT_LEAST8_MAX``); the default prefix of such a net gets ``_net``
  appended, an explicit ``--prefix`` is refused;
* a host hook is *reserved* (:func:`hook_reserved`) when it is a keyword, a member the hooks
  struct always has (``user``, ``on_instant``, ``trace``) or a macro of those headers
  (``EOF``, ``NULL``, ``isnan``) or of the support files (``PNL_RT``); its field gets
  ``_hook`` appended.

The lists below are the identifiers (without a leading underscore) of those headers in the
GNU C library, a superset of what ISO C and POSIX put there; ``tests/test_c_reserved.py``
compiles a net named after the prefix of each identifier that ``gcc`` reports on the machine
running the tests, and a hook named after each macro and member.

>>> prefix_reserved("uint32"), prefix_reserved("size"), prefix_reserved("producer_consumer")
(True, True, False)
>>> hook_reserved("trace"), hook_reserved("EOF"), hook_reserved("step_x")
(True, True, False)
"""

from __future__ import annotations

import re
from functools import cache
from pathlib import Path

KEYWORDS = frozenset(
    """auto break case char const continue default do double else enum extern float for goto
    if inline int long register restrict return short signed sizeof static struct switch
    typedef union unsigned void volatile while bool true false nullptr alignas alignof
    constexpr static_assert thread_local typeof typeof_unqual _Alignas _Alignof _Atomic _BitInt
    _Bool _Complex _Decimal128 _Decimal32 _Decimal64 _Generic _Imaginary _Noreturn
    _Static_assert _Thread_local asm fortran complex imaginary noreturn user""".split()
)

HEADER_MACROS = frozenset(
    """
    BIG_ENDIAN BUFSIZ BYTE_ORDER EOF EXIT_FAILURE EXIT_SUCCESS FD_CLR FD_ISSET FD_SET
    FD_SETSIZE FD_ZERO FILENAME_MAX FOPEN_MAX FP_ILOGB0 FP_ILOGBNAN FP_INFINITE FP_NAN
    FP_NORMAL FP_SUBNORMAL FP_ZERO HUGE_VAL HUGE_VALF HUGE_VALL INFINITY INT16_C INT16_MAX
    INT16_MIN INT32_C INT32_MAX INT32_MIN INT64_C INT64_MAX INT64_MIN INT8_C INT8_MAX
    INT8_MIN INTMAX_C INTMAX_MAX INTMAX_MIN INTPTR_MAX INTPTR_MIN INT_FAST16_MAX
    INT_FAST16_MIN INT_FAST32_MAX INT_FAST32_MIN INT_FAST64_MAX INT_FAST64_MIN INT_FAST8_MAX
    INT_FAST8_MIN INT_LEAST16_MAX INT_LEAST16_MIN INT_LEAST32_MAX INT_LEAST32_MIN
    INT_LEAST64_MAX INT_LEAST64_MIN INT_LEAST8_MAX INT_LEAST8_MIN LITTLE_ENDIAN L_ctermid
    L_tmpnam MATH_ERREXCEPT MATH_ERRNO MB_CUR_MAX M_1_PI M_2_PI M_2_SQRTPI M_E M_LN10 M_LN2
    M_LOG10E M_LOG2E M_PI M_PI_2 M_PI_4 M_SQRT1_2 M_SQRT2 NAN NFDBITS NULL PDP_ENDIAN PRIX16
    PRIX32 PRIX64 PRIX8 PRIXFAST16 PRIXFAST32 PRIXFAST64 PRIXFAST8 PRIXLEAST16 PRIXLEAST32
    PRIXLEAST64 PRIXLEAST8 PRIXMAX PRIXPTR PRId16 PRId32 PRId64 PRId8 PRIdFAST16 PRIdFAST32
    PRIdFAST64 PRIdFAST8 PRIdLEAST16 PRIdLEAST32 PRIdLEAST64 PRIdLEAST8 PRIdMAX PRIdPTR
    PRIi16 PRIi32 PRIi64 PRIi8 PRIiFAST16 PRIiFAST32 PRIiFAST64 PRIiFAST8 PRIiLEAST16
    PRIiLEAST32 PRIiLEAST64 PRIiLEAST8 PRIiMAX PRIiPTR PRIo16 PRIo32 PRIo64 PRIo8 PRIoFAST16
    PRIoFAST32 PRIoFAST64 PRIoFAST8 PRIoLEAST16 PRIoLEAST32 PRIoLEAST64 PRIoLEAST8 PRIoMAX
    PRIoPTR PRIu16 PRIu32 PRIu64 PRIu8 PRIuFAST16 PRIuFAST32 PRIuFAST64 PRIuFAST8
    PRIuLEAST16 PRIuLEAST32 PRIuLEAST64 PRIuLEAST8 PRIuMAX PRIuPTR PRIx16 PRIx32 PRIx64
    PRIx8 PRIxFAST16 PRIxFAST32 PRIxFAST64 PRIxFAST8 PRIxLEAST16 PRIxLEAST32 PRIxLEAST64
    PRIxLEAST8 PRIxMAX PRIxPTR PTRDIFF_MAX PTRDIFF_MIN P_tmpdir RAND_MAX SCNd16 SCNd32
    SCNd64 SCNd8 SCNdFAST16 SCNdFAST32 SCNdFAST64 SCNdFAST8 SCNdLEAST16 SCNdLEAST32
    SCNdLEAST64 SCNdLEAST8 SCNdMAX SCNdPTR SCNi16 SCNi32 SCNi64 SCNi8 SCNiFAST16 SCNiFAST32
    SCNiFAST64 SCNiFAST8 SCNiLEAST16 SCNiLEAST32 SCNiLEAST64 SCNiLEAST8 SCNiMAX SCNiPTR
    SCNo16 SCNo32 SCNo64 SCNo8 SCNoFAST16 SCNoFAST32 SCNoFAST64 SCNoFAST8 SCNoLEAST16
    SCNoLEAST32 SCNoLEAST64 SCNoLEAST8 SCNoMAX SCNoPTR SCNu16 SCNu32 SCNu64 SCNu8 SCNuFAST16
    SCNuFAST32 SCNuFAST64 SCNuFAST8 SCNuLEAST16 SCNuLEAST32 SCNuLEAST64 SCNuLEAST8 SCNuMAX
    SCNuPTR SCNx16 SCNx32 SCNx64 SCNx8 SCNxFAST16 SCNxFAST32 SCNxFAST64 SCNxFAST8
    SCNxLEAST16 SCNxLEAST32 SCNxLEAST64 SCNxLEAST8 SCNxMAX SCNxPTR SEEK_CUR SEEK_END
    SEEK_SET SIG_ATOMIC_MAX SIG_ATOMIC_MIN SIZE_MAX TMP_MAX UINT16_C UINT16_MAX UINT32_C
    UINT32_MAX UINT64_C UINT64_MAX UINT8_C UINT8_MAX UINTMAX_C UINTMAX_MAX UINTPTR_MAX
    UINT_FAST16_MAX UINT_FAST32_MAX UINT_FAST64_MAX UINT_FAST8_MAX UINT_LEAST16_MAX
    UINT_LEAST32_MAX UINT_LEAST64_MAX UINT_LEAST8_MAX WCHAR_MAX WCHAR_MIN WCONTINUED WEXITED
    WEXITSTATUS WIFCONTINUED WIFEXITED WIFSIGNALED WIFSTOPPED WINT_MAX WINT_MIN WNOHANG
    WNOWAIT WSTOPPED WSTOPSIG WTERMSIG WUNTRACED alloca be16toh be32toh be64toh bool false
    fpclassify htobe16 htobe32 htobe64 htole16 htole32 htole64 isfinite isgreater
    isgreaterequal isinf isless islessequal islessgreater isnan isnormal isunordered le16toh
    le32toh le64toh linux math_errhandling offsetof signbit stderr stdin stdout true unix
    """.split()
)

HEADER_NAMES = HEADER_MACROS | frozenset(
    """
    FILE a64l abort abs acos acosf acosh acoshf acoshl acosl aligned_alloc arc4random
    arc4random_buf arc4random_uniform asin asinf asinh asinhf asinhl asinl at_quick_exit
    atan atan2 atan2f atan2l atanf atanh atanhf atanhl atanl atexit atof atoi atol atoll
    bcmp bcopy blkcnt_t blksize_t bsearch bzero caddr_t calloc cbrt cbrtf cbrtl ceil ceilf
    ceill clearenv clearerr clearerr_unlocked clock_t clockid_t copysign copysignf copysignl
    cos cosf cosh coshf coshl cosl ctermid daddr_t dev_t div double_t dprintf drand48
    drand48_r drem dremf dreml ecvt ecvt_r erand48 erand48_r erf erfc erfcf erfcl erff erfl
    exit exp exp2 exp2f exp2l expf expl explicit_bzero expm1 expm1f expm1l fabs fabsf fabsl
    fclose fcvt fcvt_r fd_mask fdim fdimf fdiml fdopen feof feof_unlocked ferror
    ferror_unlocked fflush fflush_unlocked ffs ffsl ffsll fgetc fgetc_unlocked fgetpos fgets
    fileno fileno_unlocked finite finitef finitel float_t flockfile floor floorf floorl fma
    fmaf fmal fmax fmaxf fmaxl fmemopen fmin fminf fminl fmod fmodf fmodl fopen fpos_t
    fprintf fputc fputc_unlocked fputs fread fread_unlocked free freopen frexp frexpf frexpl
    fsblkcnt_t fscanf fseek fseeko fsetpos fsfilcnt_t fsid_t ftell ftello ftrylockfile
    funlockfile fwrite fwrite_unlocked gamma gammaf gammal gcvt getc getc_unlocked getchar
    getchar_unlocked getdelim getenv getline getloadavg getsubopt getw gid_t hypot hypotf
    hypotl id_t ilogb ilogbf ilogbl imaxabs imaxdiv index initstate initstate_r ino_t
    int16_t int32_t int64_t int8_t int_fast16_t int_fast32_t int_fast64_t int_fast8_t
    int_least16_t int_least32_t int_least64_t int_least8_t intmax_t intptr_t isinff isinfl
    isnanf isnanl j0 j0f j0l j1 j1f j1l jn jnf jnl jrand48 jrand48_r key_t l64a labs lcong48
    lcong48_r ldexp ldexpf ldexpl ldiv lgamma lgamma_r lgammaf lgammaf_r lgammal lgammal_r
    llabs lldiv llrint llrintf llrintl llround llroundf llroundl locale_t loff_t log log10
    log10f log10l log1p log1pf log1pl log2 log2f log2l logb logbf logbl logf logl lrand48
    lrand48_r lrint lrintf lrintl lround lroundf lroundl malloc mblen mbstowcs mbtowc
    memccpy memchr memcmp memcpy memmove memset mkdtemp mkstemp mkstemps mktemp mode_t modf
    modff modfl mrand48 mrand48_r nan nanf nanl nearbyint nearbyintf nearbyintl nextafter
    nextafterf nextafterl nexttoward nexttowardf nexttowardl nlink_t nrand48 nrand48_r off_t
    on_exit open_memstream pclose perror pid_t popen posix_memalign pow powf powl printf
    pselect pthread_attr_t pthread_key_t pthread_once_t pthread_spinlock_t pthread_t
    ptrdiff_t putc putc_unlocked putchar putchar_unlocked putenv puts putw qecvt qecvt_r
    qfcvt qfcvt_r qgcvt qsort quad_t quick_exit rand rand_r random random_r realloc
    reallocarray realpath remainder remainderf remainderl remove remquo remquof remquol
    rename renameat rewind rindex rint rintf rintl round roundf roundl rpmatch scalb scalbf
    scalbl scalbln scalblnf scalblnl scalbn scalbnf scalbnl scanf seed48 seed48_r select
    setbuf setbuffer setenv setlinebuf setstate setstate_r setvbuf significand significandf
    significandl sigset_t sin sinf sinh sinhf sinhl sinl size_t snprintf sprintf sqrt sqrtf
    sqrtl srand srand48 srand48_r srandom srandom_r sscanf ssize_t stpcpy stpncpy strcasecmp
    strcasecmp_l strcat strchr strcmp strcoll strcoll_l strcpy strcspn strdup strerror
    strerror_l strerror_r strlen strncasecmp strncasecmp_l strncat strncmp strncpy strndup
    strnlen strpbrk strrchr strsep strsignal strspn strstr strtod strtof strtoimax strtok
    strtok_r strtol strtold strtoll strtoq strtoul strtoull strtoumax strtouq strxfrm
    strxfrm_l suseconds_t system tan tanf tanh tanhf tanhl tanl tempnam tgamma tgammaf
    tgammal time_t timer_t tmpfile tmpnam tmpnam_r trunc truncf truncl u_char u_int
    u_int16_t u_int32_t u_int64_t u_int8_t u_long u_quad_t u_short uid_t uint uint16_t
    uint32_t uint64_t uint8_t uint_fast16_t uint_fast32_t uint_fast64_t uint_fast8_t
    uint_least16_t uint_least32_t uint_least64_t uint_least8_t uintmax_t uintptr_t ulong
    ungetc unsetenv ushort va_list valloc vdprintf vfprintf vfscanf vprintf vscanf vsnprintf
    vsprintf vsscanf wchar_t wcstoimax wcstombs wcstoumax wctomb y0 y0f y0l y1 y1f y1l yn
    ynf ynl
    """.split()
)

_TEMPLATES = Path(__file__).with_name("templates")
_SUPPORT_DIR = Path(__file__).resolve().parents[2] / "runtime" / "c"
# the support files copied beside the generated code (cgen.SUPPORT_FILES)
SUPPORT = ("pnl_prng.h", "pnl_rt.h")


@cache
def hooks_members() -> frozenset[str]:
    """The members the hooks struct of ``net.h.j2`` always declares (read from the template)."""
    text = (_TEMPLATES / "net.h.j2").read_text(encoding="utf-8")
    body = text.split("_hooks {", 1)[1].split("_hooks_t;", 1)[0]
    body = re.sub(r"{%.*?%}.*?{%.*?%}", "", body, flags=re.S)  # the model's own hooks
    return frozenset(fn or plain for fn, plain in re.findall(r"\(\*(\w+)\)|\*(\w+);", body))


@cache
def driver_names() -> frozenset[str]:
    """The names ``driver.c.j2`` declares for itself (types, tables, functions; its hook
    wrappers are ``hook_<field>``, so ``hook_`` names are all taken)."""
    text = (_TEMPLATES / "driver.c.j2").read_text(encoding="utf-8")
    text = re.sub(r"{{.*?}}|{%.*?%}", " ", text)
    found = re.findall(
        r"^typedef struct (\w+)|^} (\w+);|^static [^=(;]*?\b(\w+)\s*[\[=(;]", text, re.M
    )
    return frozenset(n for group in found for n in group if n) | {"main", "hook_"}


@cache
def support_names() -> frozenset[str]:
    """The identifiers the support files declare (functions, types, macros: ``pnl_...``)."""
    names = {"pnl_prng", "pnl_rt"}
    for name in SUPPORT:
        try:
            text = (_SUPPORT_DIR / name).read_text(encoding="utf-8")
        except OSError:
            continue
        names.update(re.findall(r"\b(pnl_\w+|PNL_\w+)\b", text))
    return frozenset(names)


def clashes(files: dict[str, str], prefix: str) -> list[str]:
    """The names of the generated ``files`` (``<prefix>_...``, ``<PREFIX>_...``) that a header
    or a support file also declares: the exact check of an explicit prefix.

    >>> clashes({"a.h": "typedef int size_t; int size_x;"}, "size")
    ['size_t']
    """
    if prefix == "hook":
        return ["hook_... (the driver's hook wrappers)"]
    rx = re.compile(rf"\b(?:{re.escape(prefix)}|{re.escape(prefix.upper())})_\w*")
    names = HEADER_NAMES | support_names() | driver_names()
    found = {m for name, text in files.items() if name not in SUPPORT for m in rx.findall(text)}
    return sorted(found & names)


def prefix_reserved(prefix: str) -> bool:
    """Would the C prefix ``prefix`` declare a name of a header (see the module docstring)?"""
    if prefix in KEYWORDS or prefix.startswith("_"):
        return True
    low, up = prefix + "_", prefix.upper() + "_"
    names = HEADER_NAMES | support_names() | driver_names()
    return prefix in names or any(n.startswith((low, up)) for n in names)


def hook_reserved(name: str) -> bool:
    """Can ``name`` not be a field of the hooks struct (see the module docstring)?"""
    return (
        name in KEYWORDS
        or name in hooks_members()
        or name in HEADER_MACROS
        or name in support_names()  # their macros (PNL_RT(x)) would expand in a hook call
        or name.startswith("__")
        or re.match(r"_[A-Z]", name) is not None
    )


def safe_prefix(prefix: str) -> str:
    """``prefix``, or ``prefix`` with ``_net`` appended while it is reserved.

    A prefix starting with ``_`` (reserved to the implementation) gets ``net`` in front.

    >>> safe_prefix("size"), safe_prefix("robot"), safe_prefix("_tmp_x")
    ('size_net', 'robot', 'net_tmp_x')
    """
    if prefix.startswith("_"):
        prefix = "net" + prefix
    while prefix_reserved(prefix):
        prefix += "_net"
    return prefix


def safe_hook(name: str, others: set[str]) -> str:
    """The field for host hook ``name``: itself, or with ``_hook`` appended while reserved or
    the name of another hook of the net (in ``others``).

    >>> safe_hook("trace", {"trace", "trace_hook"}), safe_hook("step", {"step"})
    ('trace_hook_hook', 'step')
    """
    field = name
    while hook_reserved(field) or (field != name and field in others):
        field += "_hook"
    return field
