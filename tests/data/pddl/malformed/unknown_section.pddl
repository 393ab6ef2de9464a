(define (domain d)
  (:requirements :strips)
  (:predicate (p ?x)))
