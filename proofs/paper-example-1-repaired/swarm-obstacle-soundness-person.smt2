; swarmcheck proof obligation: obstacle-soundness/person
; claim: For dynamic obstacle 'person' (beta = 0.1, ||v||_2 <= beta): at every configuration with h >= 0, every u satisfying (9) -dp^T u <= b - ||dp||_2 beta gives B = dp^T (u - v)/||dp|| + gamma h^3 >= 0 for every obstacle velocity v with ||v||_2 <= beta (dp = p_i - p_obstacle, D_s = 0.12, gamma = 50).
; this script asserts the NEGATION of the claim: unsat means proved
(set-option :pp.decimal true)
(set-logic QF_NRA)
(declare-fun dx () Real)
(declare-fun dy () Real)
(declare-fun n () Real)
(declare-fun ux () Real)
(declare-fun uy () Real)
(declare-fun vx () Real)
(declare-fun vy () Real)
(assert (= dy 0.0))
(assert (= dx n))
(assert (>= n 0.0))
(assert (= (* n n) (+ (* dx dx) (* dy dy))))
(define-fun h () Real (- n 0.12))
(define-fun b () Real (* 50.0 h h h n))
(assert (>= h 0.0))
; the robot's row
(assert (<= (- (+ (* dx ux) (* dy uy))) (- b (* n 0.1))))
; the obstacle's velocity bound
(assert (<= (+ (* vx vx) (* vy vy)) (* 0.1 0.1)))
; negation of (5): B = dp^T (u - v)/||dp|| + gamma h^3 < 0
(assert (< (+ (/ (+ (* dx (- ux vx)) (* dy (- uy vy))) n) (* 50.0 h h h)) 0.0))
(check-sat)
(get-model)
