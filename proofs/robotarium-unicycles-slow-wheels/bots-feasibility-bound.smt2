; swarmcheck proof obligation: feasibility-bound
; claim: For every obstacle j (static: beta = 0; dynamic: none) and every estimated configuration the controller may read, h = ||dp|| - D_s >= -depth (robots as deployed, the depth being the row's estimate error bound plus the dip its as-deployed step-safe case keeps: static: 0.0352511912) (D_s = 0.27, gamma = 300, alpha = 0.09): b - ||dp||_* beta_j >= -||dp||_* alpha, and some u with ||u||_inf <= alpha satisfies the deployed row -dp^T u <= b - ||dp||_* beta_j (b = gamma h^3 ||dp||, dp = p_i - p_j, ||.||_* the dual norm of the obstacle's speed bound: ||dp||_2 for l2, which is (9), ||dp||_1 for linf).
; this script asserts the NEGATION of the claim: unsat means proved
(set-option :pp.decimal true)
(set-logic QF_NRA)
(declare-fun dx () Real)
(declare-fun dy () Real)
(declare-fun n () Real)
(assert (<= 0.0 dy))
(assert (<= dy dx))
(assert (>= n 0.0))
(assert (= (* n n) (+ (* dx dx) (* dy dy))))
(define-fun h () Real (- n 0.27))
(define-fun b () Real (* 300.0 h h h n))
(declare-fun violates_0_static () Bool)
(assert (= violates_0_static (and (>= h (- 0.03525119116293896)) (or (< (- b (* n 0.0)) (- (* n 0.09))) (and (> (- (+ (* dx 0.09) (* dy 0.09))) (- b (* n 0.0))) (> (- (+ (* dx 0.09) (* dy (- 0.09)))) (- b (* n 0.0))) (> (- (+ (* dx (- 0.09)) (* dy 0.09))) (- b (* n 0.0))) (> (- (+ (* dx (- 0.09)) (* dy (- 0.09)))) (- b (* n 0.0))))))))
(assert (or violates_0_static))
(check-sat)
(get-model)
