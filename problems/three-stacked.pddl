;; The paper's Tower of Colgate from a stack (its Fig. 8): block1 at the bottom, block2 on it, the toothpaste box on top. Goal, in the user's order: block2 at the bottom, the toothpaste box in the middle, block1 on top.
;; Geometry and sizes: domains/tabletop.geometry.toml. Poses are metres (radians for yaw) in the
;; parent's support frame; the table frame's origin is the centre of the table top, x to the
;; right and y away from the robot, whose head camera looks down from about (0, -0.9, 1.2).
(define (problem three-stacked)
  (:domain tabletop)
  (:objects
    table - table
    pr2 - robot
    table-top block-6cm colgate-box - shape
    block1 block2 colgate - solid)
  (:init
    (geometry table table-top)
    (geometry block1 block-6cm) (geometry block2 block-6cm) (geometry colgate colgate-box)
    (on block1 table) (on block2 block1) (on colgate block2)
    (clear colgate)
    (handempty pr2)
    (= (x block1) 0.0) (= (y block1) 0.02) (= (yaw block1) 0.0)
    (= (x block2) 0.0) (= (y block2) 0.0) (= (yaw block2) 0.0)
    (= (x colgate) 0.0) (= (y colgate) 0.0) (= (yaw colgate) 0.0))
  (:goal (and (on block2 table) (on colgate block2) (on block1 colgate))))
