"""zerog's physically consistent estimate next to clarabel on the same conic program.

The problems and clarabel's formulation are those of tests/python/test_consistent_oracle.py
(the noisy simulated KR210, a physical truth and one the constraints must correct, the default
prior weight and a strong one). Prints, per problem, the median time of ``ident.consistent``
(zerog's log-barrier method, through the Python binding) and of clarabel (PyPI wheel, PSD
cones with SciPy's BLAS/LAPACK; setup + solve, and its own solve time) at the test's tight
tolerance 1e-12 and at clarabel's default 1e-8, and the objectives relative to ||tau||^2.

Usage: .venv/bin/python tools/identify_peer/consistent_vs_clarabel.py [runs]   (default 20;
needs the zerog package and tools/pybind/requirements.txt)
"""
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "tests/python"))

import zerog  # noqa: E402
from test_consistent_oracle import (  # noqa: E402
    consistent_problem,
    kr210_identifications,
    objective,
    solve_with_clarabel,
)


def median_ms(runs, solve):
    times, result = [], None
    for _ in range(runs):
        start = time.perf_counter()
        result = solve()
        times.append(time.perf_counter() - start)
    return result, 1e3 * statistics.median(times)


def main():
    runs = int(sys.argv[1]) if len(sys.argv) > 1 else 20
    model = zerog.Model.default_robot()
    identifications = kr210_identifications(model)
    solve_with_clarabel(consistent_problem(identifications["physical"], model, 1e-6))  # loads BLAS
    print(f"median of {runs} runs; f = objective / ||tau||^2 (clarabel's from its own x)")
    print(
        f"{'case':<13} {'weight':>6} | {'zerog ms':>8} {'steps':>5} {'f zerog':>19} | "
        f"{'clarabel 1e-12 ms (solve)':>25} {'it':>3} {'f - f zerog':>11} | "
        f"{'clarabel 1e-8 ms (solve)':>24} {'it':>3} {'f - f zerog':>11}"
    )
    for case, ident in identifications.items():
        for weight in (1e-6, 1e-2):
            pb = consistent_problem(ident, model, weight)
            estimate, zerog_ms = median_ms(runs, lambda: ident.consistent(model, prior_weight=weight))
            f_zerog = objective(pb, estimate.parameters)
            row = f"{case:<13} {weight:>6g} | {zerog_ms:>8.2f} {estimate.newton_steps:>5} {f_zerog:>19.12e} |"
            for tolerance in (1e-12, 1e-8):
                (x, solution, _), ms = median_ms(runs, lambda: solve_with_clarabel(pb, tolerance))
                timing = f"{ms:.2f} ({1e3 * solution.solve_time:.2f})"
                row += f" {timing:>{25 if tolerance == 1e-12 else 24}} {solution.iterations:>3}"
                row += f" {objective(pb, x) - f_zerog:>11.2e} |"
            print(row.rstrip(" |"))


if __name__ == "__main__":
    main()
