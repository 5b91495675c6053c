; Two blocks stacked, b on a; the goal reverses the order (one of the paper's scenes, in blocks form).
(define (problem blocks-reverse-stack)
  (:domain blocks)
  (:objects a b - block)
  (:init (ontable a) (on b a) (clear b) (handempty))
  (:goal (on a b)))
