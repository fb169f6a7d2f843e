<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="NpcGenerator" guid="{0b6392d6-c42d-68fe-abd8-d3c490dce801}" description="Control prediction generator of networked predictive control (Liu et al., IFAC 2005): each sample, a packet stamped t with the controls u(t|t)..u(t+N|t) of eq. (21), from a Diophantine output predictor and the nominal controller C u = D e. Decoupled timing: no output depends on an input of the same communication point, so any master computes the same" version="0.1.0" generationTool="fmu-npc 0.1.0" variableNamingConvention="structured" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="NpcGenerator" needsExecutionTool="false" canHandleVariableCommunicationStepSize="false" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Notable events of a step: packets ignored, fallback engaged or released"/>
    <Category name="logCalls" description="Every FMI function call"/>
    <Category name="logStatusWarning" description="Warnings (always reported, whatever the logging settings)"/>
    <Category name="logStatusError" description="Errors, each naming the function, the variable or parameter and the rule (always reported, whatever the logging settings)"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="100" stepSize="1"/>
  <ModelVariables>
    <ScalarVariable name="Ts" valueReference="0" description="Sample period: the FMU samples every Ts seconds after the start" causality="parameter" variability="fixed">
      <Real start="1" unit="s" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="A[0]" valueReference="1" description="Predictor model: coefficient of z^-0 in A(z^-1)" causality="parameter" variability="fixed">
      <Real start="1"/>
    </ScalarVariable>
    <ScalarVariable name="A[1]" valueReference="2" description="Predictor model: coefficient of z^-1 in A(z^-1)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="A[2]" valueReference="3" description="Predictor model: coefficient of z^-2 in A(z^-1)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="A[3]" valueReference="4" description="Predictor model: coefficient of z^-3 in A(z^-1)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="A[4]" valueReference="5" description="Predictor model: coefficient of z^-4 in A(z^-1)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="A[5]" valueReference="6" description="Predictor model: coefficient of z^-5 in A(z^-1)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="A[6]" valueReference="7" description="Predictor model: coefficient of z^-6 in A(z^-1)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="A[7]" valueReference="8" description="Predictor model: coefficient of z^-7 in A(z^-1)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="A[8]" valueReference="9" description="Predictor model: coefficient of z^-8 in A(z^-1)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="B[0]" valueReference="10" description="Predictor model: coefficient of z^-0 in B(z^-1)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="B[1]" valueReference="11" description="Predictor model: coefficient of z^-1 in B(z^-1)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="B[2]" valueReference="12" description="Predictor model: coefficient of z^-2 in B(z^-1)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="B[3]" valueReference="13" description="Predictor model: coefficient of z^-3 in B(z^-1)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="B[4]" valueReference="14" description="Predictor model: coefficient of z^-4 in B(z^-1)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="B[5]" valueReference="15" description="Predictor model: coefficient of z^-5 in B(z^-1)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="B[6]" valueReference="16" description="Predictor model: coefficient of z^-6 in B(z^-1)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="B[7]" valueReference="17" description="Predictor model: coefficient of z^-7 in B(z^-1)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="B[8]" valueReference="18" description="Predictor model: coefficient of z^-8 in B(z^-1)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="delay" valueReference="19" description="Predictor model: plant delay d &gt;= 1" causality="parameter" variability="fixed">
      <Integer start="1" min="1"/>
    </ScalarVariable>
    <ScalarVariable name="C[0]" valueReference="20" description="Nominal controller C u(t) = D e(t+d): coefficient of z^-0 in C(z^-1)" causality="parameter" variability="fixed">
      <Real start="1"/>
    </ScalarVariable>
    <ScalarVariable name="C[1]" valueReference="21" description="Nominal controller C u(t) = D e(t+d): coefficient of z^-1 in C(z^-1)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="C[2]" valueReference="22" description="Nominal controller C u(t) = D e(t+d): coefficient of z^-2 in C(z^-1)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="C[3]" valueReference="23" description="Nominal controller C u(t) = D e(t+d): coefficient of z^-3 in C(z^-1)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="C[4]" valueReference="24" description="Nominal controller C u(t) = D e(t+d): coefficient of z^-4 in C(z^-1)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="C[5]" valueReference="25" description="Nominal controller C u(t) = D e(t+d): coefficient of z^-5 in C(z^-1)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="C[6]" valueReference="26" description="Nominal controller C u(t) = D e(t+d): coefficient of z^-6 in C(z^-1)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="C[7]" valueReference="27" description="Nominal controller C u(t) = D e(t+d): coefficient of z^-7 in C(z^-1)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="C[8]" valueReference="28" description="Nominal controller C u(t) = D e(t+d): coefficient of z^-8 in C(z^-1)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="D[0]" valueReference="29" description="Nominal controller C u(t) = D e(t+d): coefficient of z^-0 in D(z^-1)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="D[1]" valueReference="30" description="Nominal controller C u(t) = D e(t+d): coefficient of z^-1 in D(z^-1)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="D[2]" valueReference="31" description="Nominal controller C u(t) = D e(t+d): coefficient of z^-2 in D(z^-1)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="D[3]" valueReference="32" description="Nominal controller C u(t) = D e(t+d): coefficient of z^-3 in D(z^-1)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="D[4]" valueReference="33" description="Nominal controller C u(t) = D e(t+d): coefficient of z^-4 in D(z^-1)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="D[5]" valueReference="34" description="Nominal controller C u(t) = D e(t+d): coefficient of z^-5 in D(z^-1)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="D[6]" valueReference="35" description="Nominal controller C u(t) = D e(t+d): coefficient of z^-6 in D(z^-1)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="D[7]" valueReference="36" description="Nominal controller C u(t) = D e(t+d): coefficient of z^-7 in D(z^-1)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="D[8]" valueReference="37" description="Nominal controller C u(t) = D e(t+d): coefficient of z^-8 in D(z^-1)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="N" valueReference="38" description="Horizon: a packet holds u(t|t)..u(t+N|t); the largest forward delay compensated" causality="parameter" variability="fixed">
      <Integer start="25" min="0" max="32"/>
    </ScalarVariable>
    <ScalarVariable name="feedbackDelay" valueReference="39" description="Backward delay f: the predictor uses y(t-f) and predicts later outputs" causality="parameter" variability="fixed">
      <Integer start="0" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="preview" valueReference="40" description="The input r at sample t is the reference for sample t + preview" causality="parameter" variability="fixed">
      <Integer start="0" min="0" max="100000"/>
    </ScalarVariable>
    <ScalarVariable name="meas.stamp" valueReference="41" description="Stamp s of the newest measurement packet received (-1: none)" causality="input" variability="discrete">
      <Integer start="-1"/>
    </ScalarVariable>
    <ScalarVariable name="meas.y[0]" valueReference="42" description="Measurement y(s-0)" causality="input" variability="discrete">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="meas.y[1]" valueReference="43" description="Measurement y(s-1)" causality="input" variability="discrete">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="meas.y[2]" valueReference="44" description="Measurement y(s-2)" causality="input" variability="discrete">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="meas.y[3]" valueReference="45" description="Measurement y(s-3)" causality="input" variability="discrete">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="meas.y[4]" valueReference="46" description="Measurement y(s-4)" causality="input" variability="discrete">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="meas.y[5]" valueReference="47" description="Measurement y(s-5)" causality="input" variability="discrete">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="meas.y[6]" valueReference="48" description="Measurement y(s-6)" causality="input" variability="discrete">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="meas.y[7]" valueReference="49" description="Measurement y(s-7)" causality="input" variability="discrete">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="r" valueReference="50" description="Reference r(t + preview)" causality="input" variability="discrete">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="ctrl.stamp" valueReference="51" description="Stamp of the control packet: the current sample t" causality="output" variability="discrete" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="ctrl.u[0]" valueReference="52" description="Control prediction u(t+0|t) (0 beyond N)" causality="output" variability="discrete" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="ctrl.u[1]" valueReference="53" description="Control prediction u(t+1|t) (0 beyond N)" causality="output" variability="discrete" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="ctrl.u[2]" valueReference="54" description="Control prediction u(t+2|t) (0 beyond N)" causality="output" variability="discrete" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="ctrl.u[3]" valueReference="55" description="Control prediction u(t+3|t) (0 beyond N)" causality="output" variability="discrete" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="ctrl.u[4]" valueReference="56" description="Control prediction u(t+4|t) (0 beyond N)" causality="output" variability="discrete" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="ctrl.u[5]" valueReference="57" description="Control prediction u(t+5|t) (0 beyond N)" causality="output" variability="discrete" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="ctrl.u[6]" valueReference="58" description="Control prediction u(t+6|t) (0 beyond N)" causality="output" variability="discrete" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="ctrl.u[7]" valueReference="59" description="Control prediction u(t+7|t) (0 beyond N)" causality="output" variability="discrete" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="ctrl.u[8]" valueReference="60" description="Control prediction u(t+8|t) (0 beyond N)" causality="output" variability="discrete" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="ctrl.u[9]" valueReference="61" description="Control prediction u(t+9|t) (0 beyond N)" causality="output" variability="discrete" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="ctrl.u[10]" valueReference="62" description="Control prediction u(t+10|t) (0 beyond N)" causality="output" variability="discrete" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="ctrl.u[11]" valueReference="63" description="Control prediction u(t+11|t) (0 beyond N)" causality="output" variability="discrete" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="ctrl.u[12]" valueReference="64" description="Control prediction u(t+12|t) (0 beyond N)" causality="output" variability="discrete" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="ctrl.u[13]" valueReference="65" description="Control prediction u(t+13|t) (0 beyond N)" causality="output" variability="discrete" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="ctrl.u[14]" valueReference="66" description="Control prediction u(t+14|t) (0 beyond N)" causality="output" variability="discrete" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="ctrl.u[15]" valueReference="67" description="Control prediction u(t+15|t) (0 beyond N)" causality="output" variability="discrete" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="ctrl.u[16]" valueReference="68" description="Control prediction u(t+16|t) (0 beyond N)" causality="output" variability="discrete" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="ctrl.u[17]" valueReference="69" description="Control prediction u(t+17|t) (0 beyond N)" causality="output" variability="discrete" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="ctrl.u[18]" valueReference="70" description="Control prediction u(t+18|t) (0 beyond N)" causality="output" variability="discrete" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="ctrl.u[19]" valueReference="71" description="Control prediction u(t+19|t) (0 beyond N)" causality="output" variability="discrete" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="ctrl.u[20]" valueReference="72" description="Control prediction u(t+20|t) (0 beyond N)" causality="output" variability="discrete" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="ctrl.u[21]" valueReference="73" description="Control prediction u(t+21|t) (0 beyond N)" causality="output" variability="discrete" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="ctrl.u[22]" valueReference="74" description="Control prediction u(t+22|t) (0 beyond N)" causality="output" variability="discrete" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="ctrl.u[23]" valueReference="75" description="Control prediction u(t+23|t) (0 beyond N)" causality="output" variability="discrete" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="ctrl.u[24]" valueReference="76" description="Control prediction u(t+24|t) (0 beyond N)" causality="output" variability="discrete" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="ctrl.u[25]" valueReference="77" description="Control prediction u(t+25|t) (0 beyond N)" causality="output" variability="discrete" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="ctrl.u[26]" valueReference="78" description="Control prediction u(t+26|t) (0 beyond N)" causality="output" variability="discrete" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="ctrl.u[27]" valueReference="79" description="Control prediction u(t+27|t) (0 beyond N)" causality="output" variability="discrete" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="ctrl.u[28]" valueReference="80" description="Control prediction u(t+28|t) (0 beyond N)" causality="output" variability="discrete" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="ctrl.u[29]" valueReference="81" description="Control prediction u(t+29|t) (0 beyond N)" causality="output" variability="discrete" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="ctrl.u[30]" valueReference="82" description="Control prediction u(t+30|t) (0 beyond N)" causality="output" variability="discrete" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="ctrl.u[31]" valueReference="83" description="Control prediction u(t+31|t) (0 beyond N)" causality="output" variability="discrete" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="ctrl.u[32]" valueReference="84" description="Control prediction u(t+32|t) (0 beyond N)" causality="output" variability="discrete" initial="calculated">
      <Real/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="52" dependencies=""/>
      <Unknown index="53" dependencies=""/>
      <Unknown index="54" dependencies=""/>
      <Unknown index="55" dependencies=""/>
      <Unknown index="56" dependencies=""/>
      <Unknown index="57" dependencies=""/>
      <Unknown index="58" dependencies=""/>
      <Unknown index="59" dependencies=""/>
      <Unknown index="60" dependencies=""/>
      <Unknown index="61" dependencies=""/>
      <Unknown index="62" dependencies=""/>
      <Unknown index="63" dependencies=""/>
      <Unknown index="64" dependencies=""/>
      <Unknown index="65" dependencies=""/>
      <Unknown index="66" dependencies=""/>
      <Unknown index="67" dependencies=""/>
      <Unknown index="68" dependencies=""/>
      <Unknown index="69" dependencies=""/>
      <Unknown index="70" dependencies=""/>
      <Unknown index="71" dependencies=""/>
      <Unknown index="72" dependencies=""/>
      <Unknown index="73" dependencies=""/>
      <Unknown index="74" dependencies=""/>
      <Unknown index="75" dependencies=""/>
      <Unknown index="76" dependencies=""/>
      <Unknown index="77" dependencies=""/>
      <Unknown index="78" dependencies=""/>
      <Unknown index="79" dependencies=""/>
      <Unknown index="80" dependencies=""/>
      <Unknown index="81" dependencies=""/>
      <Unknown index="82" dependencies=""/>
      <Unknown index="83" dependencies=""/>
      <Unknown index="84" dependencies=""/>
      <Unknown index="85" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="52" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41"/>
      <Unknown index="53" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41"/>
      <Unknown index="54" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41"/>
      <Unknown index="55" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41"/>
      <Unknown index="56" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41"/>
      <Unknown index="57" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41"/>
      <Unknown index="58" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41"/>
      <Unknown index="59" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41"/>
      <Unknown index="60" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41"/>
      <Unknown index="61" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41"/>
      <Unknown index="62" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41"/>
      <Unknown index="63" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41"/>
      <Unknown index="64" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41"/>
      <Unknown index="65" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41"/>
      <Unknown index="66" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41"/>
      <Unknown index="67" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41"/>
      <Unknown index="68" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41"/>
      <Unknown index="69" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41"/>
      <Unknown index="70" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41"/>
      <Unknown index="71" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41"/>
      <Unknown index="72" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41"/>
      <Unknown index="73" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41"/>
      <Unknown index="74" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41"/>
      <Unknown index="75" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41"/>
      <Unknown index="76" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41"/>
      <Unknown index="77" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41"/>
      <Unknown index="78" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41"/>
      <Unknown index="79" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41"/>
      <Unknown index="80" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41"/>
      <Unknown index="81" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41"/>
      <Unknown index="82" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41"/>
      <Unknown index="83" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41"/>
      <Unknown index="84" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41"/>
      <Unknown index="85" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
