#!/usr/bin/env bash
# Mutation testing of the soundness-critical code with mutmut 3 (not in the default test run).
#
#   tools/mutation.sh            # the LMI soundness-deciding functions (about 40 min on 1 core)
#   tools/mutation.sh analyses   # the decisive functions of lmi, valueset, kharitonov, polytopic
#   tools/mutation.sh engine     # the certificate-deciding functions of the region engine
#   tools/mutation.sh proofs     # ball-arithmetic cell re-check and parameter-map verify
#   tools/mutation.sh claims     # claim-bound verify code: its own files and fast tests,
#                                # in a fresh scratch copy (mutants-claims-claims/),
#                                # see docs/mutation.md
#   tools/mutation.sh claims-core   # only the claim primitives (analyses/claims.py,
#                                   # timevarying/claim.py)
#   tools/mutation.sh claims-balls  # the outward-rounded ranges and the finite-burn
#                                   # ball re-check
#   tools/mutation.sh claims-envelope  # the envelope certificate's claim and verify
#   tools/mutation.sh claims-envelope-proof  # the rest of the envelope's verify (long)
#   tools/mutation.sh claims 'NAME' ...  # re-run named mutants of a claims profile
#   tools/mutation.sh all        # every function of the configured files ([tool.mutmut])
#   tools/mutation.sh 'robustyaw.analyses.balls.*'   # any mutmut name patterns
#
# Configuration (files, test subset) is [tool.mutmut] in pyproject.toml; mutants and
# results live in mutants/ (git-ignored). Afterwards: `python -m mutmut results` lists
# survivors, `python -m mutmut show NAME` shows one. docs/mutation.md records the last
# score and justifies every surviving mutant.
set -euo pipefail
cd "$(dirname "$0")/.."

C='robustyaw.analyses.certificate'
V='robustyaw.analyses.verification'
SOUNDNESS=(
    "$C.xǁSolverStatusǁfrom_cvxpy*"
    "$C.xǁLyapunovCertificateǁ__post_init__*"
    "$C.xǁLyapunovCertificateǁverify*"
    "$C.xǁLyapunovCertificateǁcertified*"
    "$C.x__ro*"
    "robustyaw.analyses.lmi_checks.*"
    "robustyaw.analyses.balls.*"
    "$V.xǁCheckǁ*"
    "$V.xǁVerificationReportǁ__post_init__*"
    "$V.xǁVerificationReportǁfrom_checks*"
    "$V.xǁVerificationReportǁfailure*"
    "$V.xǁVerificationReportǁcombine*"
    "$V.xǁVerificationReportǁ__bool__*"
    "$V.x_partition_check*"
)
A='robustyaw.analyses'
ANALYSES=(
    "$A.lmi.x__solve*" "$A.lmi.x__check_common*" "$A.lmi.x__value*"
    "$A.valueset.x_frequency_cutoff*" "$A.valueset.x__part_bound*"
    "$A.valueset.x__derivative_bounds*" "$A.valueset.x__interval_margins*"
    "$A.valueset.x_zero_exclusion_test*" "$A.valueset.x__vertices*" "$A.valueset.x__jw_powers*"
    "$A.kharitonov.x_kharitonov_polynomials*" "$A.kharitonov.x_kharitonov*"
    "$A.kharitonov.x__abscissa*"
    "$A.polytopic.x_segment_crossings*" "$A.polytopic.x_vertex_lemma_applies*"
    "$A.polytopic.x__degree_invariant*" "$A.polytopic.x_vertex_test*"
    "$A.polytopic.x_edge_test*" "$A.polytopic.x_hurwitz_matrix*"
)
R='robustyaw.region'
B='robustyaw.region.oracles.xǁBernsteinOracleǁ'
Y='robustyaw.region.yaw_oracle.xǁYawOracleǁ'
ENGINE=(
    "$R.engine.x_verify_cells*" "$R.engine.x_cover_is_complete*" "$R.engine.x_replay_boxes*"
    "$R.engine.x_full_boxes*" "$R.engine.x__degree_ok*" "$R.engine.x__centre_ok*"
    "$R.exact.x_exact_bernstein_bounds*" "$R.exact.x_exact_routh*"
    "$R.exact.x_exact_centre_and_degree*" "$R.exact.x_exact_member*"
    "$R.oracles.x_frequency_cutoff_from_bounds*" "$R.oracles.x__dense*"
    "$R.oracles.x__arb_matrix*" "$R.oracles.x__transform_axis*" "$R.oracles.x__cutoff_arb*"
    "${B}_parts*" "${B}prepare*" "${B}bound*" "${B}coefficient_bounds*" "${B}cutoff*"
    "${B}rigorous_bound*" "${B}rigorous_cutoff_ok*"
    "$R.yaw_oracle.x__q*" "${Y}prepare*" "${Y}bound*" "${Y}_magnitude*" "${Y}modulus*"
    "${Y}cutoff*" "${Y}rigorous_bound*" "${Y}rigorous_modulus*" "${Y}rigorous_cutoff_ok*"
    "$R.yaw_oracle.x_lower_min*" "$R.yaw_oracle.x_quad_min*"
    "$R.yaw_oracle.x_actuator_ball_minimum*" "$R.yaw_oracle.x_rigorous_support*"
    "$R.yaw_oracle.x__frequency_balls*" "$R.yaw_oracle.x__actuator_balls*"
    "$R.yaw_oracle.x__gain_balls*" "$R.yaw_oracle.x__rigorous_modulus*"
    "$R.yaw_oracle.x__rigorous_cutoff*"
    "$R.yaw_kernel.x_coefficient_ranges*" "$R.yaw_kernel.x_min_actuator*"
    "$R.yaw_kernel.x_support*" "$R.yaw_kernel.x_lipschitz*" "$R.yaw_kernel.x_cutoff*"
    "$R.yaw_kernel.x_modulus_margin*"
    "$A.bernstein.x__conversion*" "$A.bernstein.x_bernstein_matrices*"
    "$A.bernstein.x_bernstein_transform*"
)
PROOFS=(
    "robustyaw.timevarying.cell_balls.*"
    "robustyaw.region.parameter_map.xǁParameterMapǁverify*"
    "robustyaw.region.parameter_map.x__flag*"
)
CLAIMS=(      # what rests on the primitives of claims-core (run that profile for those)
    "robustyaw.timevarying.gain_cell.xǁCellCertificateǁclaim_checks*"
    "robustyaw.timevarying.gain_cell.xǁCellCertificateǁverify*"
    "robustyaw.timevarying.cell_region.xǁTimeVaryingRegionǁverify_all*"
    "robustyaw.timevarying.cell_region.x__disjoint*"
    "robustyaw.region.window.x_cells_well_formed*"
    "robustyaw.region.window.x_cells_disjoint*"
    "robustyaw.region.certified.xǁCertifiedRegionǁ__post_init__*"
    "robustyaw.region.certified.xǁCertifiedRegionǁclaim_checks*"
    "robustyaw.region.certified.xǁCertifiedRegionǁ_boxes_cover*"
    "robustyaw.region.certified.xǁCertifiedRegionǁverify*"
    "robustyaw.region.certified.x_family_covers*"
    "robustyaw.analyses.certificate.xǁLyapunovCertificateǁclaim_checks*"
    "robustyaw.timevarying.finite_burn.xǁFiniteBurnCertificateǁclaim_checks*"
)
CLAIMS_BALLS=(
    "robustyaw.model.enclosure.*"
    "robustyaw.timevarying.burn_balls.*"
)
E='robustyaw.timevarying.envelope'
# what ties an envelope certificate to the claim it is used for (each mutant runs the
# envelope tests, about 10 s: see docs/mutation.md for the narrowing)
CLAIMS_ENVELOPE=(
    "$E.xǁEnvelopeClaimǁof*" "$E.xǁEnvelopeClaimǁcovered_by*"
    "$E.xǁEnvelopeCertificateǁcertified*" "$E.xǁEnvelopeCertificateǁverify*"
)
# the rest of the envelope's verify (field validation, structure, the proof and its
# internals): not in the run of docs/mutation.md, run on request
CLAIMS_ENVELOPE_PROOF=(
    "$E.xǁEnvelopeClaimǁ__post_init__*" "$E.x_make_grid*" "${E}_verify.*"
    "${E}_checks.x_mu_check*" "${E}_modal.x_metzler_check*"
)
CLAIMS_TESTS='["tests/test_claims_mutants.py", "tests/test_enclosure.py"]'
if [[ $# -gt 0 && $1 == claims* ]]; then
    # the claim checks have their own fast tests (stored certificates, no LMI solve): run
    # them in a scratch copy whose [tool.mutmut] names those files and tests only
    profile=$1
    shift
    case $profile in
        claims-core)
            files='"robustyaw/analyses/claims.py", "robustyaw/timevarying/claim.py"'
            names=("robustyaw.analyses.claims.*" "robustyaw.timevarying.claim.*") ;;
        claims)
            files='"robustyaw/timevarying/gain_cell.py", "robustyaw/timevarying/cell_region.py",
                "robustyaw/region/window.py", "robustyaw/region/certified.py",
                "robustyaw/analyses/certificate.py", "robustyaw/timevarying/finite_burn.py"'
            names=("${CLAIMS[@]}") ;;
        claims-balls)
            files='"robustyaw/model/enclosure.py", "robustyaw/timevarying/burn_balls.py"'
            names=("${CLAIMS_BALLS[@]}") ;;
        claims-envelope)
            files='"robustyaw/timevarying/envelope.py", "robustyaw/timevarying/envelope_verify.py"'
            CLAIMS_TESTS='["tests/test_envelope.py"]'
            names=("${CLAIMS_ENVELOPE[@]}") ;;
        claims-envelope-proof)
            files='"robustyaw/timevarying/envelope.py", "robustyaw/timevarying/envelope_verify.py",
                "robustyaw/timevarying/envelope_checks.py", "robustyaw/timevarying/envelope_modal.py"'
            CLAIMS_TESTS='["tests/test_envelope.py"]'
            names=("${CLAIMS_ENVELOPE_PROOF[@]}") ;;
        *) echo "unknown profile $profile (claims, claims-core, claims-balls, claims-envelope," \
                "claims-envelope-proof)" >&2
           exit 2 ;;
    esac
    # further arguments: mutant names to (re-)run instead of the whole profile
    if [[ $# -gt 0 ]]; then names=("$@"); fi
    # a fresh scratch copy every time: a copy left from an earlier run of other code makes
    # mutmut's clean run fail or, worse, score stale mutants
    work="$PWD/mutants-claims-$profile"
    rm -rf "$work"
    mkdir -p "$work"
    cp -r robustyaw tests examples pyproject.toml "$work"/
    find "$work" -name __pycache__ -prune -exec rm -rf {} +
    python - "$work/pyproject.toml" "[$files]" "$CLAIMS_TESTS" <<'PY'
import re, sys
path, files, tests = sys.argv[1:]
text = open(path).read()
block = ('[tool.mutmut]\nsource_paths = ["robustyaw"]\nonly_mutate = ' + files + '\n'
         'pytest_add_cli_args_test_selection = ' + tests + '\n'
         'pytest_add_cli_args = ["-p", "no:cacheprovider", "-q", "-x", "-n", "0"]\n'
         'also_copy = ["tests", "examples"]\n')
text = re.sub(r"\[tool\.mutmut\].*?(?=^\[|\Z)", block, text, flags=re.S | re.M)
open(path, "w").write(text)
PY
    cd "$work"
    # the unmutated code must pass its test subset, in this copy, before any mutant runs
    tests=$(python -c "import json, sys; print(' '.join(json.loads(sys.argv[1])))" "$CLAIMS_TESTS")
    # shellcheck disable=SC2086
    if ! PYTHONPATH="$work" nice python -m pytest -p no:cacheprovider -q -n 0 $tests; then
        echo "clean test run failed in $work: fix the tests before mutating" >&2
        exit 1
    fi
    set -- "${names[@]}"
elif [[ $# -eq 0 ]]; then
    set -- "${SOUNDNESS[@]}"
elif [[ $1 == analyses ]]; then
    set -- "${ANALYSES[@]}"
elif [[ $1 == engine ]]; then
    set -- "${ENGINE[@]}"
elif [[ $1 == proofs ]]; then
    set -- "${PROOFS[@]}"
elif [[ $1 == all ]]; then
    shift
fi
nice python -m mutmut run --max-children "${MUTMUT_CHILDREN:-1}" "$@"
python -m mutmut results
