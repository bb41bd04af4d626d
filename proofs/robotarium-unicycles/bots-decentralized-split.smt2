; swarmcheck proof obligation: decentralized-split
; claim: With dp = p_i - p_j (the sign under which (5), (7), (8) agree), for every configuration and all inputs u_i, u_j: (7) -dp^T u_i <= alpha_i/(alpha_i+alpha_j) b and (8) dp^T u_j <= alpha_j/(alpha_i+alpha_j) b imply B_ij = dp^T (u_i - u_j)/||dp|| + gamma h^3 >= 0 (alpha_i = 0.09, alpha_j = 0.09, D_s = 0.27, gamma = 300).
; this script asserts the NEGATION of the claim: unsat means proved
(set-option :pp.decimal true)
(set-logic QF_NRA)
(declare-fun n () Real)
(declare-fun uix () Real)
(declare-fun ujx () Real)
(assert (> n 0.0))
(define-fun h () Real (- n 0.27))
(define-fun b () Real (* 300.0 h h h n))
; (7) for robot i: -dp^T u_i <= alpha_i/(alpha_i+alpha_j) b
(assert (<= (- (* n uix)) (* (/ 0.09 (+ 0.09 0.09)) b)))
; (8) for robot j: dp^T u_j <= alpha_j/(alpha_i+alpha_j) b
(assert (<= (* n ujx) (* (/ 0.09 (+ 0.09 0.09)) b)))
; negation of (5) B_ij >= 0, B_ij = dp^T (u_i - u_j)/||dp|| + gamma h^3
(assert (< (+ (/ (* n (- uix ujx)) n) (* 300.0 h h h)) 0.0))
(check-sat)
(get-model)
