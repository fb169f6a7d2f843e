<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="ContinuousPlant" guid="{a586cd36-cd61-69b1-a04a-2844bd9a9e8e}" description="Continuous-time SISO plant G(s) = num(s) / den(s), strictly proper, of order up to 8, starting at rest; the input is held between communication points and the state advances exactly (zero-order hold, matrix exponential). Decoupled timing: no output depends on an input of the same communication point, so any master computes the same" version="0.1.0" generationTool="fmu-npc 0.1.0" variableNamingConvention="structured" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="ContinuousPlant" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logEvents" description="None: the plant reports no events"/>
    <Category name="logCalls" description="Every FMI function call"/>
    <Category name="logStatusWarning" description="Warnings (always reported, whatever the logging settings)"/>
    <Category name="logStatusError" description="Errors, each naming the function, the variable or parameter and the rule (always reported, whatever the logging settings)"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="10" stepSize="0.01"/>
  <ModelVariables>
    <ScalarVariable name="num[0]" valueReference="0" description="Coefficient of s^0 in the numerator num(s)" causality="parameter" variability="fixed">
      <Real start="1"/>
    </ScalarVariable>
    <ScalarVariable name="num[1]" valueReference="1" description="Coefficient of s^1 in the numerator num(s)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="num[2]" valueReference="2" description="Coefficient of s^2 in the numerator num(s)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="num[3]" valueReference="3" description="Coefficient of s^3 in the numerator num(s)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="num[4]" valueReference="4" description="Coefficient of s^4 in the numerator num(s)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="num[5]" valueReference="5" description="Coefficient of s^5 in the numerator num(s)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="num[6]" valueReference="6" description="Coefficient of s^6 in the numerator num(s)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="num[7]" valueReference="7" description="Coefficient of s^7 in the numerator num(s)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="num[8]" valueReference="8" description="Coefficient of s^8 in the numerator num(s)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="den[0]" valueReference="9" description="Coefficient of s^0 in the denominator den(s); the order is the highest i with den[i] != 0" causality="parameter" variability="fixed">
      <Real start="1"/>
    </ScalarVariable>
    <ScalarVariable name="den[1]" valueReference="10" description="Coefficient of s^1 in the denominator den(s); the order is the highest i with den[i] != 0" causality="parameter" variability="fixed">
      <Real start="1"/>
    </ScalarVariable>
    <ScalarVariable name="den[2]" valueReference="11" description="Coefficient of s^2 in the denominator den(s); the order is the highest i with den[i] != 0" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="den[3]" valueReference="12" description="Coefficient of s^3 in the denominator den(s); the order is the highest i with den[i] != 0" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="den[4]" valueReference="13" description="Coefficient of s^4 in the denominator den(s); the order is the highest i with den[i] != 0" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="den[5]" valueReference="14" description="Coefficient of s^5 in the denominator den(s); the order is the highest i with den[i] != 0" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="den[6]" valueReference="15" description="Coefficient of s^6 in the denominator den(s); the order is the highest i with den[i] != 0" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="den[7]" valueReference="16" description="Coefficient of s^7 in the denominator den(s); the order is the highest i with den[i] != 0" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="den[8]" valueReference="17" description="Coefficient of s^8 in the denominator den(s); the order is the highest i with den[i] != 0" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="u" valueReference="18" description="Input u(t), held from one communication point to the next" causality="input" variability="continuous">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="y" valueReference="19" description="Output y(t); does not depend on u(t) (G is strictly proper)" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="20" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="20" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
