; swarmcheck proof obligation: joint-feasibility
; claim: No dynamic obstacle moves, so at every configuration in the safe set u = 0 satisfies the speed box (alpha = 0.09) and every row: robot neighbours (7) and walls, discs and static obstacles (9) with beta = 0, whose right-hand sides are >= 0 when h >= 0 (D_s = 0.27, gamma = 300); hence all rows are jointly feasible.
; this script asserts the NEGATION of the claim: unsat means proved
(set-option :pp.decimal true)
(set-logic QF_NRA)
(declare-fun n () Real)
(assert (>= (- n 0.27) 0.0))
(define-fun h () Real (- n 0.27))
(define-fun b () Real (* 300.0 h h h n))
; u = 0 violates the box, a robot row (7), or a static row (9) with beta = 0
(assert (or (< 0.09 0.0) (< (* (/ 0.09 (+ 0.09 0.09)) b) 0.0) (< (- b (* n 0.0)) 0.0)))
(check-sat)
(get-model)
