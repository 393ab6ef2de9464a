(define (domain blocksworld-typed)
  (:predicates (p)))
