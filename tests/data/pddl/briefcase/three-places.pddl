; Everything starts in the briefcase: two things to two places, the briefcase ends at home.
(define (problem three-places)
  (:domain briefcase)
  (:objects home office library - location book paycheck pen - portable)
  (:init (at-b home) (at book home) (at paycheck home) (at pen home)
         (in book) (in paycheck) (in pen))
  (:goal (and (at book library) (at paycheck office) (at-b home) (at pen home))))
