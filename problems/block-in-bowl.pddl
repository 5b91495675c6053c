;; A block and a bowl on the table (the bowl that 'just happened to appear' in the paper's Fig. 3). Goal: the block in the bowl.
;; Geometry and sizes: domains/tabletop.geometry.toml. Poses are metres (radians for yaw) in the
;; parent's support frame; the table frame's origin is the centre of the table top, x to the
;; right and y away from the robot, whose head camera looks down from about (0, -0.9, 1.2).
(define (problem block-in-bowl)
  (:domain tabletop)
  (:objects
    table - table
    pr2 - robot
    table-top block-6cm bowl-16cm - shape
    block1 - solid
    bowl - container)
  (:init
    (geometry table table-top)
    (geometry block1 block-6cm) (geometry bowl bowl-16cm)
    (on block1 table) (on bowl table)
    (clear block1) (clear bowl)
    (handempty pr2)
    (= (x block1) -0.1) (= (y block1) 0.0) (= (yaw block1) 0.0)
    (= (x bowl) 0.1) (= (y bowl) 0.02) (= (yaw bowl) 0.0))
  (:goal (and (in block1 bowl))))
