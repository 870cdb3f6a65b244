"""Train the built-in reader's clause-intent classifier and write ``src/meia/data/nlu_classifier.json``. Prints JSON.

    .venv/bin/python scripts/train_nlu_classifier.py [--c C] [--check] [--out PATH]

The training rows are the clause bank (``meia/data/nlu_clauses.json``) and the lexicon's prototype sentences, each put
through the reader's own normalisation (`meia.agent.nlu.clause_text`) and encoded with the packaged all-MiniLM-L6-v2
(batched; the reader encodes one clause at a time, which differs by float rounding only). Without ``--c`` the regularisation
is chosen by 5-fold stratified cross-validation on the rows alone (macro F1; no case file, development set or
benchmark is read). ``--check`` retrains and compares with the shipped weights instead of writing (exit 1 if any
training row's class probabilities differ by more than 1e-3; float rounding of the encodings moves them by <1e-4). Deterministic: the folds are seeded and lbfgs is deterministic.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

GRID = (0.5, 1.0, 2.0, 4.0, 8.0, 16.0)


def rows_and_vectors():
    from meia.agent import clause_model, nlu

    bank = clause_model.read_bank()
    rows = clause_model.training_rows(bank, nlu.PROTOTYPES, nlu.clause_text)
    model = nlu.load_model()
    # batched for speed: the vectors differ from the reader's one-at-a-time ones by float rounding (~1e-7) only
    vectors = model.encode([text for _, text in rows], batch_size=64, normalize_embeddings=True, show_progress_bar=False)
    return bank, rows, np.asarray(vectors, dtype=np.float64)


def cross_validate(rows, vectors, c: float) -> dict:
    from sklearn.linear_model import LogisticRegression
    from sklearn.metrics import accuracy_score, f1_score
    from sklearn.model_selection import StratifiedKFold

    labels = np.array([intent for intent, _ in rows])
    pred = np.empty_like(labels)
    for train, test in StratifiedKFold(n_splits=5, shuffle=True, random_state=0).split(vectors, labels):
        model = LogisticRegression(C=c, max_iter=5000, class_weight="balanced").fit(vectors[train], labels[train])  # default tol: a figure, not the weights
        pred[test] = model.predict(vectors[test])
    return {"C": c, "accuracy": round(float(accuracy_score(labels, pred)), 4),
            "macro_f1": round(float(f1_score(labels, pred, average="macro")), 4)}


def main(argv=None) -> int:
    from meia.agent import clause_model, nlu

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--c", type=float, default=None, help="regularisation (default: chosen by cross-validation)")
    parser.add_argument("--check", action="store_true", help="retrain and compare with the shipped weights")
    parser.add_argument("--out", default=str(Path(__file__).resolve().parents[1] / "src/meia/data" / clause_model.WEIGHTS_FILE))
    args = parser.parse_args(argv)

    bank, rows, vectors = rows_and_vectors()
    sha = clause_model.digest(bank, nlu.PROTOTYPES)
    if args.check:
        shipped = json.loads(Path(args.out).read_text(encoding="utf-8"))
        weights = clause_model.fit(rows, vectors, shipped["C"], sha)
        diff = max(float(np.abs(np.asarray(weights[k]) - np.asarray(shipped[k])).max()) for k in ("coef", "intercept"))
        ours, theirs = (clause_model.ClauseClassifier.from_weights(w) for w in (weights, shipped))
        p_diff = max(abs(ours.proba(v)[k] - theirs.proba(v)[k]) for v in vectors for k in ours.classes)
        same = weights["classes"] == shipped["classes"] and weights["sources_sha256"] == shipped["sources_sha256"]
        print(json.dumps({"check": args.out, "same_sources": same, "max_abs_diff": diff, "max_proba_diff": p_diff}))
        return 0 if same and p_diff <= 1e-3 else 1
    cv = [cross_validate(rows, vectors, c) for c in ((args.c,) if args.c else GRID)]
    best = max(cv, key=lambda r: (r["macro_f1"], -r["C"]))
    weights = clause_model.fit(rows, vectors, best["C"], sha) | {"cross_validation": cv}
    Path(args.out).write_text(json.dumps(weights) + "\n", encoding="utf-8")
    counts = {}
    for intent, _ in rows:
        counts[intent] = counts.get(intent, 0) + 1
    print(json.dumps({"out": args.out, "n_rows": len(rows), "rows_per_intent": counts, "chosen_C": best["C"],
                      "cross_validation": cv}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
