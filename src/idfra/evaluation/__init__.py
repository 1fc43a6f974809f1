"""The paper's evaluations (§IV), behind `idfra evaluate`.

recognition   recognise(client, image, target, ...) -> ImageRecognition (VLM ranking test)
distractors   OBJECT_POOL, sample_candidates(target, k, rng) (never the target or a synonym)
feasibility   resolve_plan(source, blocks), feasibility_table(entries, n=) (Table II)
iterations    iteration_rows(run_dir) -> IterationsReport (iterative improvement)
"""
